// adhuc_fuzz_seeds OUT: writes the seed corpus of every fuzz target,
// OUT/<target>/<name>, from the engine's own writers (DatasetWriter,
// ActivityModel::save, HogModel::save) and the libraries' writers (PCL's PCD
// writer, matio), so that every seed is a file the engine meets in use. The
// seeds are committed in fuzz/seeds/; rerun this (tools/fuzz.sh --seeds)
// when a format changes. Every seed must be accepted by its target
// (tests/test_fuzz_regressions.cpp checks).
#include <matio.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "adhuc/backend.hpp"
#include "adhuc/description/hog3d.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/openni2.hpp"
#include "adhuc/sources/rosbag.hpp"
#include "targets.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void put(const fs::path& out, const std::string& target, const std::string& name,
         const std::string& bytes) {
  fs::create_directories(out / target);
  std::ofstream(out / target / name, std::ios::binary) << bytes;
}

void armiSeeds(const fs::path& out, const fs::path& work) {
  const std::vector<std::string> activities = {"bend", "clap", "wave"};
  const fs::path root = work / "armi";
  armi::DatasetWriter writer(root, activities);
  CameraIntrinsics cam;
  cam.width = 8;
  cam.height = 6;
  cam.fx = cam.fy = 7;
  cam.cx = 3.5;
  cam.cy = 2.5;
  for (const char* id : {"color", "depth"}) {
    const bool color = std::string(id) == "color";
    writer.beginSequence(id, color ? std::optional(armi::Split::Train) : std::nullopt, cam);
    armi::SequenceLabels labels;
    for (int i = 0; i < 3; ++i) {
      RgbdFrame f;
      f.index = i;
      f.camera = cam;
      f.depthM = Image<float>(8, 6, 0.0f);
      for (int y = 1; y < 5; ++y)
        for (int x = 2; x < 6; ++x) f.depthM.at(x, y) = 1.5f + 0.01f * float(x + i);
      if (color) f.color = Image<Rgb8>(8, 6, Rgb8{std::uint8_t(40 * i), 90, 200});
      writer.writeFrame(f);
      PersonTruth p;
      p.id = 1;
      p.box = {2, 1, 4, 4};
      p.center = {0.1, 0.0, 1.5};
      if (i == 1) p.visible = 0.75;
      labels.frames[i] = {p};
    }
    labels.people.push_back({1, {{"clap", 0, 1}, {"wave", 2, 2}}});
    writer.endSequence(labels);
  }
  writer.commit();
  put(out, "armi_dataset", "dataset.json", slurp(root / "dataset.json"));
  // Both sequences have the same camera and labels: one seed each.
  put(out, "armi_camera", "camera.json", slurp(root / "color/camera.json"));
  put(out, "armi_labels", "labels.json", slurp(root / "color/labels.json"));
  put(out, "armi_frame_png", "depth16",
      std::string(1, '\0') + slurp(root / "color/depth/000000.png"));
  put(out, "armi_frame_png", "color8", std::string(1, '\1') + slurp(root / "color/rgb/000000.png"));
}

// 16x12 organized clouds (readOrganizedPcd needs 100 finite points to recover
// the intrinsics) in each of PCD's encodings, with and without color.
void pcdSeeds(const fs::path& out, const fs::path& work) {
  pcl::PointCloud<pcl::PointXYZRGBA> rgb;
  rgb.width = 16;
  rgb.height = 12;
  rgb.resize(16 * 12);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) {
      auto& p = rgb.at(x, y);
      p.z = 2.0f + 0.01f * float(x);
      p.x = (float(x) - 7.5f) * p.z / 14.0f;
      p.y = (float(y) - 5.5f) * p.z / 14.0f;
      p.r = std::uint8_t(10 * x), p.g = std::uint8_t(20 * y), p.b = 7, p.a = 255;
    }
  rgb.at(3, 4).z = std::numeric_limits<float>::quiet_NaN();
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(rgb, xyz);
  pcl::PCDWriter w;
  const fs::path f = work / "seed.pcd";
  w.writeASCII(f.string(), xyz);
  put(out, "pcd", "xyz_ascii.pcd", slurp(f));
  w.writeBinary(f.string(), rgb);
  put(out, "pcd", "xyzrgba_binary.pcd", slurp(f));
  w.writeBinaryCompressed(f.string(), rgb);
  put(out, "pcd", "xyzrgba_compressed.pcd", slurp(f));
  w.writeBinaryCompressed(f.string(), xyz);
  put(out, "pcd", "xyz_compressed.pcd", slurp(f));
}

// Small recordings from OniWriter (depth uncompressed, 16z and 16zT, with
// and without color), and one frame of each codec for oni_frame: a codec
// byte (0 NONE, 1 16zP, 2 16zT, 3 Im8z, 4 JPEG), width - 1, height - 1,
// then the payload.
void oniSeeds(const fs::path& out, const fs::path& work) {
  CameraIntrinsics cam;
  cam.width = 8, cam.height = 6;
  cam.fx = cam.fy = 7;
  cam.cx = 3.5, cam.cy = 2.5;
  const fs::path f = work / "seed.oni";
  auto write = [&](const std::string& name, bool color, openni2::DepthCodec codec) {
    openni2::OniWriter w(f, cam, color, codec);
    for (int i = 0; i < 2; ++i) {
      RgbdFrame fr;
      fr.index = i;
      fr.camera = cam;
      fr.depthM = Image<float>(8, 6, 2.0f);
      for (int x = 0; x < 8; ++x) fr.depthM.at(x, 2) = 1.0f + 0.003f * float(x * x + i);
      fr.depthM.at(3, 3) = 0.0f;
      fr.depthM.at(4, 4) = 7.5f;
      if (color) fr.color = Image<Rgb8>(8, 6, Rgb8{std::uint8_t(40 * i), 90, 200});
      w.write(fr);
    }
    w.close();
    put(out, "oni", name, slurp(f));
  };
  write("depth_color_none.oni", true, openni2::DepthCodec::None);
  write("depth_16z.oni", false, openni2::DepthCodec::Z16);
  write("depth_color_16zt.oni", true, openni2::DepthCodec::Z16Table);
  auto frame = [&](const std::string& name, int codec, int w, int h, const std::string& payload) {
    std::string b;
    b.push_back(char(codec)), b.push_back(char(w - 1)), b.push_back(char(h - 1));
    put(out, "oni_frame", name, b + payload);
  };
  auto bytes = [](std::initializer_list<int> v) {
    std::string s;
    for (int x : v) s.push_back(char(x));
    return s;
  };
  frame("none", 0, 4, 2, std::string(16, '\x07'));
  frame("16z", 1, 4, 2, bytes({0xE8, 0x03, 0x66, 0x6F, 0xC0, 0xFF, 0x03, 0xE8, 0xE1}));
  frame("16zt", 2, 5, 1, bytes({3, 0, 0xF4, 0x01, 0xE8, 0x03, 0xDC, 0x05, 0, 0, 0x5D, 0x5D, 0xE1}));
  frame("8z", 3, 2, 1, bytes({100, 0xE1, 0xF6, 0x4F, 0x20, 0x6D}));
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", cv::Mat(8, 16, CV_8UC3, cv::Scalar(10, 200, 30)), jpg);
  frame("jpeg", 4, 16, 8, std::string(jpg.begin(), jpg.end()));
}

// UTD-MHAD's layout: d_depth, 240 x 320 x N, uint16 millimetres (the real
// files) or double, MAT 5, zlib-compressed or not.
void matSeeds(const fs::path& out, const fs::path& work) {
  const fs::path f = work / "seed.mat";
  auto write = [&](const std::string& name, matio_classes cls, matio_compression compression,
                   std::size_t frames) {
    fs::remove(f);
    mat_t* mat = Mat_CreateVer(f.c_str(), nullptr, MAT_FT_MAT5);
    if (!mat) throw std::runtime_error("matio cannot create " + f.string());
    std::size_t dims[3] = {240, 320, frames};
    const std::size_t n = 240 * 320 * frames;
    std::vector<std::uint16_t> u16(n, 0);
    std::vector<double> f64(n, 0);
    for (std::size_t t = 0; t < frames; ++t)
      for (std::size_t x = 140; x < 180; ++x)
        for (std::size_t y = 60; y < 200; ++y) {
          const std::size_t i = y + 240 * (x + 320 * t);
          u16[i] = std::uint16_t(2000 + x + t);
          f64[i] = double(u16[i]);
        }
    matvar_t* var = Mat_VarCreate(
        "d_depth", cls, cls == MAT_C_UINT16 ? MAT_T_UINT16 : MAT_T_DOUBLE, 3, dims,
        cls == MAT_C_UINT16 ? static_cast<void*>(u16.data()) : f64.data(), MAT_F_DONT_COPY_DATA);
    Mat_VarWrite(mat, var, compression);
    Mat_VarFree(var);
    Mat_Close(mat);
    put(out, "utd_mat", name, slurp(f));
  };
  write("uint16_zlib.mat", MAT_C_UINT16, MAT_COMPRESSION_ZLIB, 2);
  write("double_zlib.mat", MAT_C_DOUBLE, MAT_COMPRESSION_ZLIB, 1);
  write("uint16_plain.mat", MAT_C_UINT16, MAT_COMPRESSION_NONE, 1);
}

// A 12-word, 3-activity model trained on random histograms (the file's
// layout is what matters, not its accuracy), and the shipped rejector.
void modelSeeds(const fs::path& out, const fs::path& work) {
  auto backend = makeCpuReferenceBackend();
  recognition::ActivityModel m;
  m.name = "seed";
  m.activities = {"bend", "clap", "wave"};
  m.codebook.words = recognition::DescriptorMatrix(description::kDescriptorLength);
  std::vector<std::uint16_t> row(std::size_t(description::kDescriptorLength), 0);
  for (int w = 0; w < 12; ++w) {
    row[std::size_t(w)] = 100;
    m.codebook.words.addQuantized(row);
  }
  std::mt19937_64 rng(7);
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  for (int i = 0; i < 30; ++i) {
    std::vector<int> words;
    for (int k = 0; k < 20; ++k) words.push_back((4 * (i % 3) + int(rng() % 4)) % 12);
    rows.push_back(recognition::wordHistogram(words, 12));
    labels.push_back(i % 3);
  }
  recognition::SvmParameters sp;
  sp.cGrid = {1.0};
  sp.gammaScales = {1.0};
  recognition::trainSvms(*backend, m, recognition::histogramRows(rows, 12), labels, sp);
  m.save(work / "model.json");
  put(out, "activity_model", "model.json", slurp(work / "model.json"));
  localization::HogModel::simDefault()->save(work / "rejector.json");
  put(out, "hog_model", "rejector_sim.json", slurp(work / "rejector.json"));
}

// A feature cache's sequence file as FeatureCache::store writes it, less its
// final checksum (the target appends it): one instance with three
// descriptors, one never matched.
void featureCacheSeeds(const fs::path& out, const fs::path& work) {
  const recognition::FeatureCache cache(work / "feature_cache", fuzz::featureCacheFuzzKey());
  const SequenceOpener sequence = fuzz::featureCacheFuzzSequence();
  recognition::CachedSequence c;
  c.stats = {60, 1234.5, 3};
  recognition::Instance a;
  a.person = 1, a.activity = "wave", a.start = 5, a.end = 50, a.track = 2;
  std::vector<std::uint16_t> row(static_cast<std::size_t>(description::kDescriptorLength));
  for (int r = 0; r < 3; ++r) {
    for (std::size_t k = 0; k < row.size(); ++k) row[k] = std::uint16_t((k * 13 + r * 101) % 1001);
    a.descriptors.addQuantized(row);
    a.channels.push_back(0);  // AdHuC's one histogram channel
    a.places.push_back({6 + r, 40 + r, 30 + r});
  }
  recognition::Instance b;
  b.person = 2, b.activity = "clap", b.start = 0, b.end = 59;
  c.instances = {a, b};
  cache.store(sequence, c);
  const std::string bytes = slurp(cache.fileFor(sequence));
  put(out, "feature_cache", "two_instances.features", bytes.substr(0, bytes.size() - 8));
}

// Two 8x6 bags as adhuc convert writes them: depth 16UC1 with color,
// uncompressed; depth 32FC1 alone, LZ4 chunks.
void bagSeeds(const fs::path& out, const fs::path& work) {
  if (!bag::available()) return;
  CameraIntrinsics cam;
  cam.width = 8, cam.height = 6, cam.fx = cam.fy = 7, cam.cx = 3.5, cam.cy = 2.5;
  for (const bool color : {true, false}) {
    bag::BagWriterOptions o;
    o.depth = color ? bag::DepthEncoding::Uint16Millimetres : bag::DepthEncoding::Float32Metres;
    o.lz4 = !color;
    o.startStampNs = std::int64_t{1700000000} * 1000000000;
    const fs::path file = work / "seed.bag";
    bag::BagWriter w(file, o);
    for (int i = 0; i < 2; ++i) {
      RgbdFrame f;
      f.index = i;
      f.timestampS = i / 30.0;
      f.camera = cam;
      f.depthM = Image<float>(8, 6, 1.5f + 0.25f * float(i));
      if (color) f.color = Image<Rgb8>(8, 6, Rgb8{200, 120, 40});
      w.write(f);
    }
    w.finish();
    put(out, "rosbag", color ? "depth16_color.bag" : "depth32_lz4.bag", slurp(file));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: adhuc_fuzz_seeds OUT_DIR\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const fs::path work = fs::temp_directory_path() / "adhuc-fuzz-seeds-work";
    fs::remove_all(work);
    fs::create_directories(work);
    armiSeeds(out, work);
    pcdSeeds(out, work);
    oniSeeds(out, work);
    matSeeds(out, work);
    modelSeeds(out, work);
    bagSeeds(out, work);
    featureCacheSeeds(out, work);
    fs::remove_all(work);
  } catch (const std::exception& e) {
    std::cerr << "adhuc_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
