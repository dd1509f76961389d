// ROS 1 bags as sources and outputs (include/adhuc/sources/rosbag.hpp):
// what the engine writes reads back frame for frame identical; hostile bags
// (crafted with the bag layer itself, host/ros1/bag_file.hpp) get errors
// naming the file, topic and message, or a counted skip.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "adhuc/adhuc.hpp"
#include "error_of.hpp"
#include "ros1/bag_file.hpp"
#include "temp_dir.hpp"

namespace {

using namespace adhuc;
namespace fs = std::filesystem;

std::vector<RgbdFrame> simulated(int frames, std::uint64_t seed) {
  sim::SceneSimulator s(sim::SimConfig::preset("paper"), seed);
  std::vector<RgbdFrame> out;
  while (int(out.size()) < frames) out.push_back(*s.next());
  return out;
}

std::vector<RgbdFrame> readAll(const std::string& spec) {
  const auto seqs = openSequences(spec);
  EXPECT_EQ(seqs.size(), 1u);
  auto src = seqs.at(0).open();
  std::vector<RgbdFrame> out;
  while (auto f = src->next()) out.push_back(std::move(*f));
  return out;
}

template <class T>
bool sameBytes(const Image<T>& a, const Image<T>& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.sizeBytes()) == 0;
}

std::int64_t ns(double s) { return std::llround(s * 1e9); }

constexpr std::int64_t kStart = std::int64_t{1700000000} * 1000000000;

TEST(BagRoundTrip, ASimulatedSceneReadsBackFrameForFrame) {
  TempDir dir;
  const auto frames = simulated(12, 5);
  const fs::path file = dir.path / "scene.bag";
  bag::BagWriterOptions o;
  o.startStampNs = kStart;
  {
    bag::BagWriter w(file, o);
    for (const auto& f : frames) w.write(f);
    EXPECT_FALSE(fs::exists(file));  // staged until finished
    w.finish();
  }
  const auto back = readAll("bag:" + file.string());
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(back[i].index, frames[i].index);
    EXPECT_EQ(ns(back[i].timestampS), ns(frames[i].timestampS));  // the bag holds nanoseconds
    EXPECT_EQ(back[i].camera, frames[i].camera);                    // fps 30 from the stamps
    EXPECT_TRUE(sameBytes(back[i].depthM, frames[i].depthM));
    EXPECT_TRUE(sameBytes(back[i].color, frames[i].color));
  }
}

TEST(BagRoundTrip, MillimetreDepthIsTheEngineDepthRoundedToOneMillimetre) {
  TempDir dir;
  const auto frames = simulated(3, 7);
  const fs::path file = dir.path / "mm.bag";
  bag::BagWriterOptions o;
  o.depth = bag::DepthEncoding::Uint16Millimetres;
  o.lz4 = true;
  bag::BagWriter w(file, o);
  for (const auto& f : frames) w.write(f);
  w.finish();
  const auto back = readAll("bag:" + file.string() + ":color=none");
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(back[i].hasColor());
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x) {
        const double mm = std::round(double(frames[i].depthM.at(x, y)) * 1000.0);
        const float want = mm > 0 && mm <= 65535 ? float(mm * 0.001) : 0.0f;
        ASSERT_EQ(back[i].depthM.at(x, y), want) << "frame " << i << " pixel " << x << "," << y;
      }
  }
}

TEST(BagRoundTrip, AnUnfinishedWriterLeavesNothingBehind) {
  TempDir dir;
  const auto frames = simulated(2, 5);
  {
    bag::BagWriter w(dir.path / "cut.bag");
    w.write(frames[0]);
  }
  EXPECT_TRUE(fs::is_empty(dir.path));
}

TEST(BagRoundTrip, ConvertWritesABagToStandardOutputAndItsReportToStandardError) {
  TempDir dir;
  const fs::path bagFile = dir.path / "out.bag", err = dir.path / "err.txt";
  const std::string cmd = std::string(ADHUC_CLI_PATH) + " convert sim:paper:1 - --frames 2 > " +
                          bagFile.string() + " 2> " + err.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(readAll("bag:" + bagFile.string()).size(), 2u);
  std::ifstream in(err);
  const std::string report((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(report.find("-: 2 frames from simulator seed 1"), std::string::npos) << report;
}

// ---- hostile bags ---------------------------------------------------------------

rosio::ImageMsg image(std::uint32_t w, std::uint32_t h, const std::string& enc, std::int64_t t) {
  rosio::ImageMsg m;
  m.stamp = rosio::Stamp::fromNs(t);
  m.width = w, m.height = h, m.encoding = enc;
  const std::uint32_t bpp = enc == "32FC1" ? 4 : enc == "16UC1" ? 2 : 3;
  m.step = w * bpp;
  m.data.assign(std::size_t(m.step) * h, 0);
  for (std::size_t i = 0; i + 1 < m.data.size(); i += 2) m.data[i] = std::uint8_t(i % 200 + 10);
  return m;
}

rosio::CameraInfoMsg info(std::uint32_t w, std::uint32_t h) {
  rosio::CameraInfoMsg c;
  c.width = w, c.height = h;
  c.k = {525, 0, w / 2.0 - 0.5, 0, 525, h / 2.0 - 0.5, 0, 0, 1};
  return c;
}

struct Crafted {
  rosio::BagFileWriter w;
  explicit Crafted(const fs::path& p) : w(p.string(), rosio::BagCompression::None) {}
  void depth(std::int64_t t, const std::string& topic = "/cam/depth/image_raw", std::uint32_t w_ = 64,
             std::uint32_t h = 48, const std::string& enc = "16UC1") {
    w.write(topic, rosio::Stamp::fromNs(t), image(w_, h, enc, t));
  }
  // A color image whose every byte is `value`, to tell which one a frame got.
  void color(std::int64_t t, std::uint8_t value = 7, const std::string& topic = "/cam/rgb/image_raw") {
    auto m = image(64, 48, "rgb8", t);
    std::fill(m.data.begin(), m.data.end(), value);
    w.write(topic, rosio::Stamp::fromNs(t), m);
  }
  void camInfo(std::int64_t t, const std::string& topic = "/cam/depth/camera_info") {
    w.write(topic, rosio::Stamp::fromNs(t), info(64, 48));
  }
};

constexpr std::int64_t kPeriod = 33333333;

TEST(BagSourceErrors, NoDepthTopicNamesWhatTheBagHas) {
  TempDir dir;
  const fs::path file = dir.path / "nodepth.bag";
  {
    Crafted c(file);
    for (int i = 0; i < 3; ++i) c.color(kStart + i * kPeriod), c.camInfo(kStart + i * kPeriod);
    c.w.write("/cam/ir/image", rosio::Stamp::fromNs(kStart), image(64, 48, "yuv422", kStart));
    c.w.close();
  }
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find(file.string() + ": no depth topic"), std::string::npos) << e;
  EXPECT_NE(e.find("/cam/rgb/image_raw (sensor_msgs/Image rgb8)"), std::string::npos) << e;
  EXPECT_NE(e.find("/cam/ir/image (sensor_msgs/Image yuv422)"), std::string::npos) << e;
  // Named as depth, the unknown encoding is named at its message.
  const std::string e2 =
      errorOf([&] { readAll("bag:" + file.string() + ":depth=/cam/ir/image:color=none"); });
  EXPECT_NE(e2.find("/cam/ir/image message 0: encoding 'yuv422' is not depth"), std::string::npos) << e2;
}

TEST(BagSourceErrors, DepthOfAnotherSizeThanCameraInfoIsNamed) {
  TempDir dir;
  const fs::path file = dir.path / "size.bag";
  {
    Crafted c(file);
    c.camInfo(kStart);
    c.depth(kStart);
    c.depth(kStart + kPeriod, "/cam/depth/image_raw", 32, 24);
    c.w.close();
  }
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find("/cam/depth/image_raw message 1: depth is 32x24, /cam/depth/camera_info says 64x48"),
            std::string::npos)
      << e;
}

// 32FC1 depth: NaN, infinities, zero and negative values are "no reading"
// (0); every other value, the smallest subnormal included, is kept bit for bit.
TEST(BagSourceDepth, MetresThatAreNoReadingBecomeZeroAndTheRestIsKept) {
  TempDir dir;
  const fs::path file = dir.path / "metres.bag";
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> special{std::numeric_limits<float>::quiet_NaN(),
                                   -std::numeric_limits<float>::quiet_NaN(),
                                   inf,
                                   -inf,
                                   0.0f,
                                   -0.0f,
                                   -1.5f,
                                   std::numeric_limits<float>::denorm_min(),
                                   std::numeric_limits<float>::max(),
                                   2.75f};
  std::vector<float> depth(64 * 48);
  for (std::size_t i = 0; i < depth.size(); ++i)
    depth[i] = i < 100 ? special[i % special.size()] : 0.5f + 0.001f * float(i);
  {
    Crafted c(file);
    c.camInfo(kStart);
    auto m = image(64, 48, "32FC1", kStart);
    std::memcpy(m.data.data(), depth.data(), m.data.size());
    c.w.write("/cam/depth/image_raw", rosio::Stamp::fromNs(kStart), m);
    c.w.close();
  }
  const auto frames = readAll("bag:" + file.string() + ":color=none");
  ASSERT_EQ(frames.size(), 1u);
  const float* got = frames[0].depthM.data();
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const float v = depth[i];
    const float want = std::isfinite(v) && v > 0 ? v : 0.0f;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(got[i]), std::bit_cast<std::uint32_t>(want))
        << "pixel " << i << ": " << v;
  }
}

TEST(BagSourceErrors, ATruncatedBagIsNamedAndNoCameraInfoIsNamed) {
  TempDir dir;
  const fs::path file = dir.path / "cut.bag";
  {
    Crafted c(file);
    for (int i = 0; i < 20; ++i) c.depth(kStart + i * kPeriod);
    c.w.close();
  }
  const std::string noInfo = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(noInfo.find("no sensor_msgs/CameraInfo topic"), std::string::npos) << noInfo;
  fs::resize_file(file, fs::file_size(file) / 2);
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find(file.string() + ": not a readable bag"), std::string::npos) << e;
  EXPECT_NE(e.find("rosbag reindex"), std::string::npos) << e;
}

TEST(BagSourceErrors, DataShorterThanItsRowsIsNamed) {
  TempDir dir;
  const fs::path file = dir.path / "short.bag";
  {
    Crafted c(file);
    c.camInfo(kStart);
    auto m = image(64, 48, "16UC1", kStart);
    m.data.resize(100);
    c.w.write("/cam/depth/image_raw", m.stamp, m);
    c.w.close();
  }
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find("message 0: data has 100 bytes, step x height is 6144"), std::string::npos) << e;
}

TEST(BagSourceErrors, SeveralDepthTopicsAreListedUntilOneIsNamed) {
  TempDir dir;
  const fs::path file = dir.path / "two.bag";
  {
    Crafted c(file);
    c.camInfo(kStart);
    c.depth(kStart);
    c.depth(kStart, "/other/depth");
    c.w.close();
  }
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find("several depth topics (/cam/depth/image_raw, /other/depth); name one with :depth=TOPIC"),
            std::string::npos)
      << e;
  EXPECT_EQ(readAll("bag:" + file.string() + ":depth=/other/depth").size(), 1u);
  const std::string key = errorOf([&] { readAll("bag:" + file.string() + ":deph=/x"); });
  EXPECT_NE(key.find("unknown key 'deph'"), std::string::npos) << key;
}

TEST(BagSourcePairing, AColorTopicThatStopsSkipsAndCountsTheDepthWithoutColor) {
  TempDir dir;
  const fs::path file = dir.path / "stops.bag";
  {
    Crafted c(file);
    c.camInfo(kStart);
    for (int i = 0; i < 10; ++i) {
      const std::int64_t t = kStart + i * kPeriod;
      c.depth(t);
      // 5 ms either side of its depth image (nearer than the neighbours'), value 50 + i.
      if (i < 6) c.color(t + (i % 2 ? 5000000 : -5000000), std::uint8_t(50 + i));
    }
    c.w.close();
  }
  bag::BagSource src(bag::BagSpec::parse(file.string()));
  EXPECT_EQ(src.topics().color, "/cam/rgb/image_raw");
  std::vector<RgbdFrame> got;
  while (auto f = src.next()) got.push_back(std::move(*f));
  ASSERT_EQ(got.size(), 6u);
  EXPECT_EQ(src.unpairedFrames(), 4);
  EXPECT_EQ(src.depthMessages(), 10);
  for (std::size_t k = 0; k < got.size(); ++k) {
    ASSERT_TRUE(got[k].hasColor());
    EXPECT_EQ(got[k].color.at(3, 3).g, 50 + k) << "frame " << k << " got another frame's color";
    EXPECT_EQ(std::llround(got[k].timestampS * 1e9), std::int64_t(k) * kPeriod);
  }
  // With a 1 ms tolerance nothing pairs.
  bag::BagSource tight(bag::BagSpec::parse(file.string() + ":sync_ms=1"));
  while (tight.next()) {
  }
  EXPECT_EQ(tight.unpairedFrames(), 10);
}

TEST(BagSourceCompressed, CompressedDepthAndJpegColorAreDecoded) {
  TempDir dir;
  const fs::path file = dir.path / "compressed.bag";
  cv::Mat mm(48, 64, CV_16UC1), bgr(48, 64, CV_8UC3, cv::Scalar(30, 120, 200));
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) mm.at<std::uint16_t>(y, x) = std::uint16_t(500 + 10 * x + y);
  std::vector<uchar> png, jpg;
  cv::imencode(".png", mm, png);
  cv::imencode(".jpg", bgr, jpg);
  {
    Crafted c(file);
    c.camInfo(kStart);
    rosio::CompressedImageMsg d;
    d.stamp = rosio::Stamp::fromNs(kStart);
    d.format = "16UC1; compressedDepth png";
    d.data.assign(12, 0);
    d.data.insert(d.data.end(), png.begin(), png.end());
    c.w.write("/cam/depth/image_raw/compressedDepth", d.stamp, d);
    rosio::CompressedImageMsg col;
    col.stamp = d.stamp;
    col.format = "rgb8; jpeg compressed bgr8";
    col.data.assign(jpg.begin(), jpg.end());
    c.w.write("/cam/rgb/image_raw/compressed", d.stamp, col);
    c.w.close();
  }
  const auto f = readAll("bag:" + file.string());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].depthM.at(3, 2), float(double(500 + 30 + 2) * 0.001));
  const cv::Mat decoded = cv::imdecode(jpg, cv::IMREAD_COLOR);
  const cv::Vec3b p = decoded.at<cv::Vec3b>(10, 10);
  EXPECT_EQ(f[0].color.at(10, 10), (Rgb8{p[2], p[1], p[0]}));
}

// A bag's bytes, patched in place where `key` (a header field's name and
// '=') occurs: the `bytes` after it replaced.
void patchField(const fs::path& file, const std::string& key, const std::string& bytes, int nth = -1) {
  std::string all;
  {
    std::ifstream in(file, std::ios::binary);
    all.assign(std::istreambuf_iterator<char>(in), {});
  }
  int seen = 0;
  for (std::size_t at = all.find(key); at != std::string::npos; at = all.find(key, at + 1), ++seen)
    if (nth < 0 || seen == nth) all.replace(at + key.size(), bytes.size(), bytes);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << all;
}

// One camera_info and one 64x48 depth image, in uncompressed or LZ4 chunks.
fs::path smallBag(const fs::path& dir, bool lz4) {
  const fs::path file = dir / (lz4 ? "small_lz4.bag" : "small.bag");
  rosio::BagFileWriter w(file.string(), lz4 ? rosio::BagCompression::Lz4 : rosio::BagCompression::None);
  w.write("/cam/depth/camera_info", rosio::Stamp::fromNs(kStart), info(64, 48));
  w.write("/cam/depth/image_raw", rosio::Stamp::fromNs(kStart), image(64, 48, "16UC1", kStart));
  w.close();
  return file;
}

TEST(BagStructure, LengthsAndPointersLibrosbagWouldTrustAreRefusedFirst) {
  TempDir dir;
  ASSERT_EQ(readAll("bag:" + smallBag(dir.path, false).string()).size(), 1u);
  // A compressed chunk that says it holds 2 GiB.
  const fs::path big = smallBag(dir.path, true);
  ASSERT_EQ(readAll("bag:" + big.string()).size(), 1u);
  patchField(big, std::string("size=", 5), std::string("\x00\x00\x00\x80", 4));
  std::string e = errorOf([&] { readAll("bag:" + big.string()); });
  EXPECT_NE(e.find("bytes uncompressed (at most 1 GiB)"), std::string::npos) << e;
  // An index for a connection the bag never defines (librosbag dereferences null).
  const fs::path conn = smallBag(dir.path, false);
  std::string all;
  {
    std::ifstream in(conn, std::ios::binary);
    all.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t index = all.find(std::string("op=\x04", 4));
  ASSERT_NE(index, std::string::npos);
  const std::size_t field = all.rfind("conn=", index + 64);
  ASSERT_NE(field, std::string::npos);
  all.replace(field + 5, 4, std::string("\x63\x00\x00\x00", 4));
  std::ofstream(conn, std::ios::binary | std::ios::trunc) << all;
  e = errorOf([&] { readAll("bag:" + conn.string()); });
  EXPECT_NE(e.find("which the bag never defines"), std::string::npos) << e;
}

TEST(BagStructure, AMessageOfAnotherDefinitionIsNamed) {
  TempDir dir;
  const fs::path file = smallBag(dir.path, false);
  patchField(file, "md5sum=", "f");  // every connection's md5sum, one hex digit changed
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find("of another definition (md5sum f"), std::string::npos) << e;
}

TEST(BagSourceCompressed, ACompressedImageOfAnotherSizeIsRefusedBeforeDecoding) {
  TempDir dir;
  const fs::path file = dir.path / "small_jpeg.bag";
  std::vector<uchar> jpg;
  cv::imencode(".jpg", cv::Mat(24, 32, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
  {
    Crafted c(file);
    c.camInfo(kStart);
    c.depth(kStart);
    rosio::CompressedImageMsg col;
    col.stamp = rosio::Stamp::fromNs(kStart);
    col.format = "jpeg";
    col.data.assign(jpg.begin(), jpg.end());
    c.w.write("/cam/rgb/image_raw/compressed", col.stamp, col);
    c.w.close();
  }
  const std::string e = errorOf([&] { readAll("bag:" + file.string()); });
  EXPECT_NE(e.find("compressed color (format 'jpeg') is 32x24, depth 64x48"), std::string::npos) << e;
}

}  // namespace
