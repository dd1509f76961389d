#include "targets.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "adhuc/localization/hog_rejector.hpp"
#include "localization/fnv1a.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/openni2.hpp"
#include "adhuc/sources/pcd_sequence.hpp"
#include "adhuc/sources/rosbag.hpp"
#include "adhuc/sources/utd_mhad.hpp"

namespace adhuc::fuzz {

namespace fs = std::filesystem;

namespace {

// One scratch folder per process (libFuzzer's -jobs/-workers run several),
// removed at exit.
const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("adhuc-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    static const fs::path keep = d;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(keep, ec);
    });
    return d;
  }();
  return dir;
}

void writeFile(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

// True if `read` returns, false if it throws a DataError (the answer to bad
// bytes); anything else escapes to the fuzzer.
template <class Read>
bool accepted(Read read) {
  try {
    read();
    return true;
  } catch (const DataError&) {
    return false;
  }
}

// Runs `read` on the bytes written to scratch()/name.
template <class Read>
bool throughFile(const char* name, const std::uint8_t* data, std::size_t size, Read read) {
  const fs::path file = scratch() / name;
  writeFile(file, data, size);
  return accepted([&] { read(file); });
}

const std::vector<std::string> kActivities = {"bend", "clap", "wave"};

bool armiDataset(const std::uint8_t* d, std::size_t n) {
  const fs::path root = scratch() / "dataset";
  fs::create_directories(root);
  writeFile(root / "dataset.json", d, n);
  return accepted([&] { armi::readIndex(root); });
}

bool armiCamera(const std::uint8_t* d, std::size_t n) {
  return throughFile("camera.json", d, n, [](const fs::path& f) { armi::readCamera(f); });
}

bool armiLabels(const std::uint8_t* d, std::size_t n) {
  return throughFile("labels.json", d, n,
                     [](const fs::path& f) { armi::readLabels(f, kActivities, 100); });
}

// A one-frame, 8x6 color sequence whose depth (first byte even) or color
// (odd) frame is the input; the rest of the sequence is valid.
bool armiFramePng(const std::uint8_t* d, std::size_t n) {
  static const fs::path seq = [] {
    const fs::path root = scratch() / "png-dataset";
    armi::DatasetWriter writer(root, kActivities);
    CameraIntrinsics cam;
    cam.width = 8;
    cam.height = 6;
    cam.fx = cam.fy = 7;
    cam.cx = 3.5;
    cam.cy = 2.5;
    writer.beginSequence("s", std::nullopt, cam);
    RgbdFrame f;
    f.camera = cam;
    f.depthM = Image<float>(8, 6, 2.0f);
    f.color = Image<Rgb8>(8, 6, Rgb8{10, 20, 30});
    writer.writeFrame(f);
    writer.endSequence({});
    writer.commit();
    return root / "s";
  }();
  if (n == 0) return false;
  const bool color = d[0] % 2 == 1;
  static std::string validDepth = [] {
    std::ifstream in(seq / "depth" / "000000.png", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  static std::string validColor = [] {
    std::ifstream in(seq / "rgb" / "000000.png", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  auto restore = [&](const char* dir, const std::string& bytes) {
    writeFile(seq / dir / "000000.png", reinterpret_cast<const std::uint8_t*>(bytes.data()),
              bytes.size());
  };
  restore("depth", validDepth);
  restore("rgb", validColor);
  writeFile(seq / (color ? "rgb" : "depth") / "000000.png", d + 1, n - 1);
  return accepted([&] { armi::SequenceSource(seq, kActivities).frame(0); });
}

bool pcd(const std::uint8_t* d, std::size_t n) {
  return throughFile("frame.pcd", d, n, [](const fs::path& f) { pcd::readOrganizedPcd(f); });
}

bool utdMat(const std::uint8_t* d, std::size_t n) {
  return throughFile("a1_s1_t1_depth.mat", d, n, [](const fs::path& f) { utd::readDepthMat(f); });
}

bool oni(const std::uint8_t* d, std::size_t n) {
  return throughFile("recording.oni", d, n,
                     [](const fs::path& f) { openni2::checkOniRecording(f); });
}

// One frame of a stream: byte 0 picks the codec, bytes 1 and 2 the width and
// height (1 to 256), the rest is the payload (fuzz/seeds.cpp writes them).
bool oniFrame(const std::uint8_t* d, std::size_t n) {
  if (n < 3) return false;
  static const char* codecs[] = {"NONE", "16zP", "16zT", "Im8z", "JPEG"};
  openni2::OniStreamLayout s;
  s.codec = codecs[d[0] % 5];
  s.width = int(d[1]) + 1, s.height = int(d[2]) + 1;
  const std::uint64_t pixels = std::uint64_t(s.width) * std::uint64_t(s.height);
  s.frameBytes = d[0] % 5 == 4 ? 0 : d[0] % 5 == 3 ? 3 * pixels : 2 * pixels;
  return accepted([&] {
    openni2::checkOniFrame(s, std::string_view(reinterpret_cast<const char*>(d) + 3, n - 3),
                           "frame");
  });
}

// A ROS bag read whole through bag: (the structure check, then librosbag,
// then the engine's decoding of every frame).
bool rosbag(const std::uint8_t* d, std::size_t n) {
  return throughFile("recording.bag", d, n, [](const fs::path& f) {
    bag::BagSource source(bag::BagSpec::parse(f.string()));
    while (source.next()) {
    }
  });
}

bool activityModel(const std::uint8_t* d, std::size_t n) {
  return throughFile("model.json", d, n,
                     [](const fs::path& f) { recognition::ActivityModel::load(f); });
}

bool hogModel(const std::uint8_t* d, std::size_t n) {
  return throughFile("rejector.json", d, n,
                     [](const fs::path& f) { localization::HogModel::load(f); });
}

bool featureCache(const std::uint8_t* d, std::size_t n) {
  static const recognition::FeatureCache cache(scratch() / "feature_cache", featureCacheFuzzKey());
  static const SequenceOpener sequence = featureCacheFuzzSequence();
  std::string bytes(reinterpret_cast<const char*>(d), n);
  localization::detail::Fnv1a h;
  h.bytes(bytes);
  bytes.append(reinterpret_cast<const char*>(&h.h), sizeof h.h);  // little-endian, as written
  writeFile(cache.fileFor(sequence), reinterpret_cast<const std::uint8_t*>(bytes.data()),
            bytes.size());
  return accepted([&] { cache.load(sequence); });
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = [] {
    std::vector<Target> v = {
      {"armi_dataset", "ARMI dataset.json (armi::readIndex)", armiDataset},
      {"armi_camera", "ARMI camera.json (armi::readCamera)", armiCamera},
      {"armi_labels", "ARMI labels.json (armi::readLabels)", armiLabels},
      {"armi_frame_png", "ARMI depth and color PNG frames (armi::SequenceSource::frame)",
       armiFramePng},
      {"pcd", "organized PCD frames (readOrganizedPcd)", pcd},
      {"utd_mat", "UTD-MHAD depth .mat (utd::readDepthMat)", utdMat},
      {"oni", "OpenNI recordings (openni2::checkOniRecording, before OpenNI2's player)", oni},
      {"oni_frame", "an .oni stream's frames: NONE, 16z, 16zT, 8z, JPEG (checkOniFrame)", oniFrame},
      {"activity_model", "activity model file (ActivityModel::load)", activityModel},
      {"hog_model", "HOG rejector model file (HogModel::load)", hogModel},
      {"feature_cache", "a feature cache's sequence file (FeatureCache::load)", featureCache},
    };
    // Only in a build with ROS (tools/fuzz.sh says when it is left out).
    if (bag::available()) v.push_back({"rosbag", "ROS bags (bag::BagSource, all frames)", rosbag});
    return v;
  }();
  return all;
}

const Target* findTarget(std::string_view name) {
  for (const auto& t : targets())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace adhuc::fuzz
