// ROS 1 bags as frame sources and outputs: include/adhuc/sources/rosbag.hpp.
// The bag itself is read and written by host/ros1/bag_file.cpp (C++17).
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "adhuc/error.hpp"
#include "adhuc/files.hpp"
#include "adhuc/sources/rosbag.hpp"
#include "ros1/bag_file.hpp"
#include "sources/ros_images.hpp"

namespace adhuc::bag {

namespace fs = std::filesystem;
using rosio::BagFileError;
using rosio::BagMessage;
using rosio::CameraInfoMsg;
using rosio::CompressedImageMsg;
using rosio::ImageMsg;

bool available() noexcept { return true; }

// ---- reading -----------------------------------------------------------------

}  // namespace adhuc::bag

namespace adhuc::rosio {

bool isDepthEncoding(const std::string& e) { return e == "16UC1" || e == "mono16" || e == "32FC1"; }
bool isColorEncoding(const std::string& e) {
  return e == "rgb8" || e == "bgr8" || e == "rgba8" || e == "bgra8";
}
bool isCompressedDepth(const std::string& format) {
  return format.find("compressedDepth") != std::string::npos;
}

namespace {

// The row bytes of an image, checked against its declared size.
void checkLayout(const ImageMsg& m, std::size_t bytesPerPixel, const std::string& where) {
  if (m.width == 0 || m.height == 0 || m.width > 16384 || m.height > 16384)
    throw DataError(where + ": an image of " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                    " pixels (1 to 16384 each way)");
  if (m.step < std::uint64_t(m.width) * bytesPerPixel)
    throw DataError(where + ": step " + std::to_string(m.step) + " is less than width " +
                    std::to_string(m.width) + " x " + std::to_string(bytesPerPixel) + " bytes");
  if (m.data.size() < std::uint64_t(m.step) * m.height)
    throw DataError(where + ": data has " + std::to_string(m.data.size()) + " bytes, step x height is " +
                    std::to_string(std::uint64_t(m.step) * m.height));
}

template <class T>
T pixel(const ImageMsg& m, int x, int y) {
  T v;
  const std::uint8_t* p = m.data.data() + std::size_t(y) * m.step + std::size_t(x) * sizeof(T);
  if (!m.bigEndian) {
    std::memcpy(&v, p, sizeof v);
  } else {
    std::uint8_t b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof v);
  }
  return v;
}

// The width and height a PNG (IHDR) or baseline/progressive JPEG (SOF0-2)
// declares, read before decoding so that an image of another size never
// reaches the decoder's allocation; nullopt if it is neither.
std::optional<std::pair<int, int>> encodedSize(const std::uint8_t* p, std::size_t n) {
  auto be16 = [&](std::size_t i) { return (int(p[i]) << 8) | int(p[i + 1]); };
  static const std::uint8_t png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::memcmp(p, png, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0) {
    const std::uint64_t w = std::uint64_t(be16(16)) << 16 | std::uint64_t(be16(18));
    const std::uint64_t h = std::uint64_t(be16(20)) << 16 | std::uint64_t(be16(22));
    if (w > 16384 || h > 16384) return std::pair{-1, -1};
    return std::pair{int(w), int(h)};
  }
  if (n < 4 || p[0] != 0xff || p[1] != 0xd8) return std::nullopt;
  for (std::size_t i = 2; i + 9 < n;) {  // markers: FF xx, then a 2-byte length
    if (p[i] != 0xff) return std::nullopt;
    const std::uint8_t marker = p[i + 1];
    if (marker == 0xff) {  // a fill byte
      ++i;
      continue;
    }
    // SOF0-SOF15 but DHT (C4), JPG (C8) and DAC (CC): height, then width.
    if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc)
      return std::pair{be16(i + 7), be16(i + 5)};
    i += 2 + std::size_t(be16(i + 2));
  }
  return std::nullopt;
}

// cv::imdecode, whose own errors (cv::Exception) become DataErrors.
cv::Mat decode(const cv::Mat& bytes, int flags) {
  try {
    return cv::imdecode(bytes, flags);
  } catch (const cv::Exception&) {
    return {};
  }
}

}  // namespace

Image<float> depthFromImage(const ImageMsg& m, const std::string& where) {
  Image<float> d(int(m.width), int(m.height));
  const bool metres = m.encoding == "32FC1";
  checkLayout(m, metres ? 4 : 2, where);
  for (int y = 0; y < int(m.height); ++y) {
    float* out = d.data() + std::size_t(y) * m.width;
    if (metres) {
      if (m.bigEndian) {
        for (int x = 0; x < int(m.width); ++x) out[x] = pixel<float>(m, x, y);
      } else {
        std::memcpy(out, m.data.data() + std::size_t(y) * m.step, std::size_t(m.width) * 4);
      }
      // NaN, inf, <= 0: no reading. (v > 0 && v < inf) is false for NaN;
      // written as a select, without a branch, so that it vectorizes.
      for (int x = 0; x < int(m.width); ++x) {
        const float v = out[x];
        out[x] = (v > 0.0f && v < std::numeric_limits<float>::infinity()) ? v : 0.0f;
      }
    } else {  // 16UC1, mono16: millimetres
      for (int x = 0; x < int(m.width); ++x)
        out[x] = float(double(pixel<std::uint16_t>(m, x, y)) * 0.001);
    }
  }
  return d;
}

// compressed_depth_image_transport: a 12-byte header (int32 format, float
// depthQuantA, depthQuantB), then a PNG of millimetres (16UC1) or of
// quantized inverse depth (32FC1: z = A / (v - B), 0 = no reading).
Image<float> depthFromCompressed(const CompressedImageMsg& m, std::pair<int, int> expected,
                                 const std::string& where) {
  const bool metres = m.format.rfind("32FC1", 0) == 0;
  if (!metres && m.format.rfind("16UC1", 0) != 0)
    throw DataError(where + ": compressed depth format '" + m.format +
                    "' is not 16UC1 or 32FC1 compressedDepth");
  // "16UC1; compressedDepth png", or before ROS Noetic "16UC1; compressedDepth" (PNG too).
  if (m.format.find("rvl") != std::string::npos || m.format.find("RVL") != std::string::npos)
    throw DataError(where + ": compressed depth format '" + m.format +
                    "': only the PNG form of compressedDepth is read, not RVL");
  if (m.data.size() <= 12) throw DataError(where + ": compressed depth has no image after its header");
  if (m.data.size() > (std::size_t{1} << 30)) throw DataError(where + ": compressed depth of more than 1 GiB");
  float quant[2];
  std::memcpy(quant, m.data.data() + 4, sizeof quant);
  const auto size = encodedSize(m.data.data() + 12, m.data.size() - 12);
  if (!size || size->first != expected.first || size->second != expected.second)
    throw DataError(where + ": compressed depth is " +
                    (size ? std::to_string(size->first) + "x" + std::to_string(size->second) : "not a PNG") +
                    ", the camera " + std::to_string(expected.first) + "x" + std::to_string(expected.second));
  const cv::Mat png(1, int(m.data.size() - 12), CV_8UC1, const_cast<std::uint8_t*>(m.data.data() + 12));
  const cv::Mat v = decode(png, cv::IMREAD_UNCHANGED);
  if (v.empty() || v.type() != CV_16UC1)
    throw DataError(where + ": compressed depth is not a 16-bit PNG");
  Image<float> d(v.cols, v.rows);
  for (int y = 0; y < v.rows; ++y)
    for (int x = 0; x < v.cols; ++x) {
      const std::uint16_t u = v.at<std::uint16_t>(y, x);
      float z = 0;
      if (!metres) {
        z = float(double(u) * 0.001);
      } else if (u != 0) {
        z = quant[0] / (float(u) - quant[1]);
        if (!std::isfinite(z) || z <= 0) z = 0;
      }
      d.at(x, y) = z;
    }
  return d;
}

Image<Rgb8> colorFromImage(const ImageMsg& m, const std::string& where) {
  const bool bgr = m.encoding[0] == 'b';
  const std::size_t channels = m.encoding.size() == 5 ? 4 : 3;  // rgba8, bgra8
  checkLayout(m, channels, where);
  Image<Rgb8> c(int(m.width), int(m.height));
  if (!bgr && channels == 3) {  // rgb8 is the engine's own layout
    for (int y = 0; y < int(m.height); ++y)
      std::memcpy(c.data() + std::size_t(y) * m.width, m.data.data() + std::size_t(y) * m.step,
                  std::size_t(m.width) * 3);
    return c;
  }
  for (int y = 0; y < int(m.height); ++y) {
    const std::uint8_t* row = m.data.data() + std::size_t(y) * m.step;
    for (int x = 0; x < int(m.width); ++x) {
      const std::uint8_t* p = row + std::size_t(x) * channels;
      c.at(x, y) = bgr ? Rgb8{p[2], p[1], p[0]} : Rgb8{p[0], p[1], p[2]};
    }
  }
  return c;
}

Image<Rgb8> colorFromCompressed(const CompressedImageMsg& m, std::pair<int, int> expected,
                                const std::string& where) {
  if (m.data.size() > (std::size_t{1} << 30)) throw DataError(where + ": compressed color of more than 1 GiB");
  const auto size = encodedSize(m.data.data(), m.data.size());
  if (!size || size->first != expected.first || size->second != expected.second)
    throw DataError(where + ": compressed color (format '" + m.format + "') is " +
                    (size ? std::to_string(size->first) + "x" + std::to_string(size->second)
                          : "not a JPEG or PNG image") +
                    ", depth " + std::to_string(expected.first) + "x" + std::to_string(expected.second));
  const cv::Mat bytes(1, int(m.data.size()), CV_8UC1, const_cast<std::uint8_t*>(m.data.data()));
  const cv::Mat bgr = decode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty())
    throw DataError(where + ": compressed color (format '" + m.format +
                    "') is not a JPEG or PNG image OpenCV can decode");
  Image<Rgb8> c(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      c.at(x, y) = {p[2], p[1], p[0]};
    }
  return c;
}

CameraIntrinsics intrinsicsOf(const CameraInfoMsg& m, const std::string& where) {
  if (m.k[0] == 0 || m.k[4] == 0)
    throw DataError(where + ": K has fx = " + std::to_string(m.k[0]) + ", fy = " + std::to_string(m.k[4]) +
                    ": the camera is not calibrated");
  if (m.width == 0 || m.height == 0 || m.width > 16384 || m.height > 16384)
    throw DataError(where + ": width x height is " + std::to_string(m.width) + "x" +
                    std::to_string(m.height));
  CameraIntrinsics cam;
  cam.width = int(m.width);
  cam.height = int(m.height);
  cam.fx = m.k[0];
  cam.cx = m.k[2];
  cam.fy = m.k[4];
  cam.cy = m.k[5];
  cam.depthScale = 0.001;
  return cam;
}

}  // namespace adhuc::rosio

namespace adhuc::bag {

namespace {

using rosio::colorFromCompressed;
using rosio::colorFromImage;
using rosio::depthFromCompressed;
using rosio::depthFromImage;
using rosio::intrinsicsOf;
using rosio::isColorEncoding;
using rosio::isCompressedDepth;
using rosio::isDepthEncoding;

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string parentOf(const std::string& topic) {
  const std::size_t slash = topic.rfind('/');
  return slash == std::string::npos ? "" : topic.substr(0, slash);
}

// Where a message must be to be read: "FILE: TOPIC message N".
std::string at(const std::string& file, const BagMessage& m) {
  return file + ": " + m.topic + " message " + std::to_string(m.index);
}

rosio::Stamp stampOf(const BagMessage& m) {
  return std::visit([](const auto& x) { return x.stamp; }, m.msg);
}

}  // namespace

namespace {

struct Candidates {
  std::vector<std::string> depth, color, info;
  std::vector<std::string> described;  // every topic with its type (and encoding), for messages
  std::map<std::string, std::string> types;
};

Candidates classify(rosio::BagFileReader& reader) {
  Candidates c;
  for (const auto& t : reader.topics()) {
    c.types[t.topic] = t.dataType;
    std::string what = t.topic + " (" + t.dataType;
    if (t.dataType == rosio::kCameraInfoType) {
      c.info.push_back(t.topic);
    } else if (t.dataType == rosio::kImageType || t.dataType == rosio::kCompressedImageType) {
      reader.select({t.topic});
      BagMessage first;
      if (reader.next(first)) {
        if (const auto* i = std::get_if<ImageMsg>(&first.msg)) {
          what += " " + i->encoding;
          if (isDepthEncoding(i->encoding)) c.depth.push_back(t.topic);
          if (isColorEncoding(i->encoding)) c.color.push_back(t.topic);
        } else if (const auto* z = std::get_if<CompressedImageMsg>(&first.msg)) {
          what += " " + z->format;
          (isCompressedDepth(z->format) ? c.depth : c.color).push_back(t.topic);
        }
      }
    }
    c.described.push_back(what + ")");
  }
  return c;
}

// One of several candidates: a raw topic is preferred over its own
// compressed transports (T/compressed, T/compressedDepth).
std::string choose(std::vector<std::string> c, const std::string& what, const std::string& key,
                   const std::string& file) {
  if (c.size() > 1)
    std::erase_if(c, [&](const std::string& t) {
      return std::find(c.begin(), c.end(), parentOf(t)) != c.end();
    });
  if (c.size() > 1)
    throw DataError(file + ": several " + what + " topics (" + joined(c) + "); name one with :" + key +
                    "=TOPIC");
  return c.empty() ? "" : c[0];
}

void requireTopic(const Candidates& c, const std::string& topic, const std::vector<std::string>& types,
                  const std::string& what, const std::string& file) {
  const auto it = c.types.find(topic);
  if (it == c.types.end())
    throw DataError(file + ": no topic " + topic + " for " + what + "; the bag has " + joined(c.described));
  if (std::find(types.begin(), types.end(), it->second) == types.end())
    throw DataError(file + ": topic " + topic + " carries " + it->second + ", not " + joined(types));
}

}  // namespace

struct BagSource::Impl {
  std::string file;
  rosio::BagFileReader reader;
  BagTopics topics;
  CameraIntrinsics camera;
  std::int64_t depthMessages = 0, unpaired = 0, frames = 0;
  std::int64_t toleranceNs = 0;
  std::optional<std::int64_t> firstNs;
  std::deque<BagMessage> depth, color;
  std::int64_t newestColorNs = 0;
  bool ended = false;

  explicit Impl(const BagSpec& spec) : file(spec.file.string()), reader(open(spec.file)) {
    try {
      findTopics(spec.topics);
      readIntrinsics();
      const std::vector<rosio::Stamp> times = reader.times(topics.depth);
      depthMessages = std::int64_t(times.size());
      if (times.size() >= 2 && times.back().ns() > times.front().ns()) {
        const double fps = double(times.size() - 1) / (double(times.back().ns() - times.front().ns()) * 1e-9);
        camera.fps = std::round(fps * 1000.0) / 1000.0;  // a stated rate, as 29.97 or 30
      }
      try {
        camera.validate(file + ": " + topics.cameraInfo);
      } catch (const InvalidArgument& e) {  // a bag's values are data, not the caller's arguments
        throw DataError(e.what());
      }
      toleranceNs = std::llround(topics.syncToleranceS.value_or(0.5 / camera.fps) * 1e9);
      std::vector<std::string> selected{topics.depth};
      if (!topics.color.empty()) selected.push_back(topics.color);
      reader.select(selected);
    } catch (const BagFileError& e) {
      throw DataError(file + ": " + e.message);
    }
  }

  static rosio::BagFileReader open(const fs::path& p) {
    std::error_code ec;
    if (!fs::exists(p, ec)) throw InvalidArgument("source 'bag:" + p.string() + "': no such file");
    if (!fs::is_regular_file(p, ec))
      throw InvalidArgument("source 'bag:" + p.string() + "': not a regular file (a bag is read with seeks)");
    try {
      return rosio::BagFileReader(p.string());
    } catch (const BagFileError& e) {
      const bool cut = e.message.find("cut off") != std::string::npos ||
                       e.message.find("past the end") != std::string::npos ||
                       e.message.find("unindexed") != std::string::npos;
      throw DataError(p.string() + ": not a readable bag (" + e.message +
                      (cut ? "; a bag whose recording was cut off needs `rosbag reindex`" : "") + ")");
    }
  }

  void findTopics(const BagTopics& named) {
    topics = named;
    const Candidates c = classify(reader);
    const std::vector<std::string> images{rosio::kImageType, rosio::kCompressedImageType};
    if (!named.depth.empty())
      requireTopic(c, named.depth, images, "depth", file);
    else
      topics.depth = choose(c.depth, "depth", "depth", file);
    if (topics.depth.empty())
      throw DataError(file + ": no depth topic (sensor_msgs/Image 16UC1, mono16 or 32FC1, or a "
                      "compressedDepth CompressedImage); the bag has " +
                      (c.described.empty() ? std::string("no topics") : joined(c.described)));
    if (named.noColor)
      topics.color.clear();
    else if (!named.color.empty())
      requireTopic(c, named.color, images, "color", file);
    else
      topics.color = choose(c.color, "color", "color", file);
    if (!named.cameraInfo.empty()) {
      requireTopic(c, named.cameraInfo, {rosio::kCameraInfoType}, "camera_info", file);
    } else {
      std::vector<std::string> info = c.info;
      if (info.size() > 1) {
        std::vector<std::string> near;
        for (const auto& t : info)
          if (parentOf(t) == parentOf(topics.depth)) near.push_back(t);
        if (!near.empty()) info = near;
      }
      topics.cameraInfo = choose(info, "camera_info", "camera_info", file);
      if (topics.cameraInfo.empty())
        throw DataError(file + ": no sensor_msgs/CameraInfo topic: the engine needs the depth camera's "
                        "intrinsics (name one with :camera_info=TOPIC)");
    }
  }

  void readIntrinsics() {
    reader.select({topics.cameraInfo});
    BagMessage m;
    if (!reader.next(m)) throw DataError(file + ": " + topics.cameraInfo + " has no messages");
    const auto* info = std::get_if<CameraInfoMsg>(&m.msg);
    if (!info) throw DataError(at(file, m) + ": not a sensor_msgs/CameraInfo");
    camera = intrinsicsOf(*info, at(file, m));
  }

  bool pull() {
    if (ended) return false;
    BagMessage m;
    try {
      if (!reader.next(m)) return !(ended = true);
    } catch (const BagFileError& e) {
      throw DataError(file + ": " + e.message);
    }
    if (m.topic == topics.depth) {
      if (!firstNs) firstNs = stampOf(m).ns();  // timestamps count from the first depth image
      depth.push_back(std::move(m));
    } else {
      // The latest color's stamp (not the largest seen: a recording whose
      // stamps jump back must not stop the look-ahead).
      newestColorNs = stampOf(m).ns();
      color.push_back(std::move(m));
      // While depth lags (or has stopped), colors wait at most 64 deep.
      if (color.size() > 64) color.pop_front();
    }
    return true;
  }

  // The color image nearest `d` within the tolerance (taken out, with every
  // older one), or none. Colors recorded more than 64 depth images after
  // `d` are not waited for.
  std::optional<BagMessage> pairFor(const BagMessage& d) {
    const std::int64_t t = stampOf(d).ns();
    while (!ended && depth.size() < 64 && (color.empty() || newestColorNs <= t + toleranceNs)) pull();
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i < color.size(); ++i) {
      const std::int64_t gap = std::llabs(stampOf(color[i]).ns() - t);
      if (gap <= toleranceNs && (!best || gap < std::llabs(stampOf(color[*best]).ns() - t))) best = i;
    }
    std::optional<BagMessage> out;
    if (best) out = std::move(color[*best]);
    const std::size_t drop = best ? *best + 1 : 0;
    color.erase(color.begin(), color.begin() + std::ptrdiff_t(drop));
    std::erase_if(color, [&](const BagMessage& c) { return stampOf(c).ns() < t - toleranceNs; });
    return out;
  }

  RgbdFrame frameOf(const BagMessage& d, const BagMessage* c) {
    const std::string where = at(file, d);
    RgbdFrame f;
    f.index = frames++;
    const std::int64_t ns = stampOf(d).ns();
    f.timestampS = double(ns - *firstNs) * 1e-9;
    f.camera = camera;
    if (const auto* i = std::get_if<ImageMsg>(&d.msg)) {
      if (!isDepthEncoding(i->encoding))
        throw DataError(where + ": encoding '" + i->encoding + "' is not depth (16UC1, mono16, 32FC1)");
      if (i->width != std::uint32_t(camera.width) || i->height != std::uint32_t(camera.height))
        throw DataError(where + ": depth is " + std::to_string(i->width) + "x" + std::to_string(i->height) +
                        ", " + topics.cameraInfo + " says " + std::to_string(camera.width) + "x" +
                        std::to_string(camera.height));
      f.depthM = depthFromImage(*i, where);
    } else if (const auto* z = std::get_if<CompressedImageMsg>(&d.msg)) {
      f.depthM = depthFromCompressed(*z, {camera.width, camera.height}, where);
    } else {
      throw DataError(where + ": not an image (a camera_info on the depth topic)");
    }
    if (f.depthM.width() != camera.width || f.depthM.height() != camera.height)
      throw DataError(where + ": depth is " + std::to_string(f.depthM.width()) + "x" +
                      std::to_string(f.depthM.height()) + ", " + topics.cameraInfo + " says " +
                      std::to_string(camera.width) + "x" + std::to_string(camera.height));
    if (!c) return f;
    const std::string cwhere = at(file, *c);
    if (const auto* i = std::get_if<ImageMsg>(&c->msg)) {
      if (!isColorEncoding(i->encoding))
        throw DataError(cwhere + ": encoding '" + i->encoding + "' is not color (rgb8, bgr8, rgba8, bgra8)");
      if (i->width != std::uint32_t(camera.width) || i->height != std::uint32_t(camera.height))
        throw DataError(cwhere + ": color is " + std::to_string(i->width) + "x" + std::to_string(i->height) +
                        ", depth " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                        " (color must be registered to depth: a depth_registered topic)");
      f.color = colorFromImage(*i, cwhere);
    } else if (const auto* z = std::get_if<CompressedImageMsg>(&c->msg)) {
      f.color = colorFromCompressed(*z, {camera.width, camera.height}, cwhere);
    } else {
      throw DataError(cwhere + ": not an image (a camera_info on the color topic)");
    }
    if (f.color.width() != f.depthM.width() || f.color.height() != f.depthM.height())
      throw DataError(cwhere + ": color is " + std::to_string(f.color.width()) + "x" +
                      std::to_string(f.color.height()) + ", depth " + std::to_string(f.depthM.width()) +
                      "x" + std::to_string(f.depthM.height()) +
                      " (color must be registered to depth: a depth_registered topic)");
    return f;
  }

  std::optional<RgbdFrame> next() {
    for (;;) {
      if (depth.empty() && !pull()) return std::nullopt;
      if (depth.empty()) continue;
      if (topics.color.empty()) {
        BagMessage d = std::move(depth.front());
        depth.pop_front();
        return frameOf(d, nullptr);
      }
      std::optional<BagMessage> c = pairFor(depth.front());
      BagMessage d = std::move(depth.front());
      depth.pop_front();
      if (c) return frameOf(d, &*c);
      ++unpaired;
    }
  }
};

BagSource::BagSource(const BagSpec& spec) : impl_(std::make_unique<Impl>(spec)) {}
BagSource::~BagSource() = default;
std::string BagSource::name() const { return "bag:" + impl_->file; }
const CameraIntrinsics& BagSource::camera() const { return impl_->camera; }
const BagTopics& BagSource::topics() const noexcept { return impl_->topics; }
std::int64_t BagSource::unpairedFrames() const noexcept { return impl_->unpaired; }
std::int64_t BagSource::depthMessages() const noexcept { return impl_->depthMessages; }
std::optional<RgbdFrame> BagSource::read() { return impl_->next(); }

// ---- writing -----------------------------------------------------------------

namespace {

ImageMsg depthMessage(const RgbdFrame& f, DepthEncoding encoding) {
  ImageMsg m;
  m.width = std::uint32_t(f.depthM.width());
  m.height = std::uint32_t(f.depthM.height());
  if (encoding == DepthEncoding::Float32Metres) {
    m.encoding = "32FC1";
    m.step = m.width * 4;
    m.bigEndian = std::endian::native == std::endian::big;  // the floats as this machine holds them
    m.data.resize(f.depthM.sizeBytes());
    std::memcpy(m.data.data(), f.depthM.data(), f.depthM.sizeBytes());
    return m;
  }
  m.encoding = "16UC1";
  m.step = m.width * 2;
  m.data.resize(std::size_t(m.step) * m.height);
  for (int y = 0; y < f.depthM.height(); ++y)
    for (int x = 0; x < f.depthM.width(); ++x) {
      const double mm = std::round(double(f.depthM.at(x, y)) * 1000.0);
      // 0 = no reading: invalid depth, and depth 16 bits of millimetres cannot hold.
      const std::uint16_t v = std::isfinite(mm) && mm > 0 && mm <= 65535 ? std::uint16_t(mm) : 0;
      std::memcpy(m.data.data() + (std::size_t(y) * m.width + std::size_t(x)) * 2, &v, 2);
    }
  return m;
}

ImageMsg colorMessage(const RgbdFrame& f) {
  ImageMsg m;
  m.width = std::uint32_t(f.color.width());
  m.height = std::uint32_t(f.color.height());
  m.encoding = "rgb8";
  m.step = m.width * 3;
  m.data.resize(f.color.sizeBytes());  // packed R, G, B: rgb8's own layout
  std::memcpy(m.data.data(), f.color.data(), f.color.sizeBytes());
  return m;
}

CameraInfoMsg cameraInfoMessage(const CameraIntrinsics& c) {
  CameraInfoMsg m;
  m.width = std::uint32_t(c.width);
  m.height = std::uint32_t(c.height);
  m.distortionModel = "plumb_bob";  // the engine's frames are undistorted: D all zero
  m.d.assign(5, 0.0);
  m.k = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  m.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.p = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  return m;
}

}  // namespace

std::atomic<int> nextStaging{0};  // several writers in one process stage apart

struct BagWriter::Impl {
  fs::path path;
  BagWriterOptions options;
  OutputTarget target;
  fs::path staging;
  std::optional<StagingGuard> guard;
  std::optional<rosio::BagFileWriter> writer;
  std::optional<CameraIntrinsics> camera;
  std::optional<bool> color;
  std::int64_t frames = 0, startNs = 0, lastNs = -1;

  Impl(fs::path p, BagWriterOptions o) : path(std::move(p)), options(std::move(o)), target(resolveOutput(path)) {
    staging = target.kind == OutputKind::Replace
                  ? target.path.parent_path() /
                        ("." + target.path.filename().string() + ".partial-" + std::to_string(::getpid()))
                  : fs::temp_directory_path() / ("adhuc-bag-" + std::to_string(::getpid()) + "-" +
                                                 std::to_string(nextStaging++) + ".bag");
  }
  ~Impl() {
    writer.reset();
    if (!staging.empty()) {
      std::error_code ec;
      fs::remove(staging, ec);
    }
  }

  void open(const RgbdFrame& f) {
    camera = f.camera;
    color = f.hasColor();
    startNs = options.startStampNs.value_or(
        std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch())
            .count() *
        std::int64_t{1000000000});
    guard.emplace(staging);
    try {
      writer.emplace(staging.string(), options.lz4 ? rosio::BagCompression::Lz4 : rosio::BagCompression::None);
    } catch (const BagFileError& e) {
      throw Error(path.string() + ": cannot write the bag (" + e.message + ")");
    }
  }

  void write(const RgbdFrame& f) {
    const std::string where = path.string() + ": frame " + std::to_string(f.index);
    if (!writer) open(f);
    if (f.depthM.width() != camera->width || f.depthM.height() != camera->height)
      throw InvalidArgument(where + ": depth is " + std::to_string(f.depthM.width()) + "x" +
                            std::to_string(f.depthM.height()) + ", the first frame's " +
                            std::to_string(camera->width) + "x" + std::to_string(camera->height));
    if (f.hasColor() != *color)
      throw InvalidArgument(where + ": color present in some frames and absent in others");
    // In integer nanoseconds: a double holds a Unix time in ns only to 256 ns.
    const double offsetNs = std::round(f.timestampS * 1e9);
    const double endNs = double(startNs) + offsetNs;
    if (!(endNs >= 1 && endNs < 4294967295e9))
      throw InvalidArgument(where + ": timestamp " + std::to_string(f.timestampS) +
                            " s is outside what a ROS time holds");
    const std::int64_t stampNs = startNs + std::int64_t(offsetNs);
    if (stampNs < lastNs) throw InvalidArgument(where + ": timestamp before the previous frame's");
    lastNs = stampNs;
    const rosio::Stamp stamp = rosio::Stamp::fromNs(stampNs);
    ImageMsg depth = depthMessage(f, options.depth);
    depth.stamp = stamp, depth.frameId = options.frameId;
    CameraInfoMsg info = cameraInfoMessage(f.camera);
    info.stamp = stamp, info.frameId = options.frameId;
    try {
      writer->write(options.depthTopic, stamp, depth);
      writer->write(options.cameraInfoTopic, stamp, info);
      if (*color) {
        ImageMsg c = colorMessage(f);
        c.stamp = stamp, c.frameId = options.frameId;
        writer->write(options.colorTopic, stamp, c);
      }
    } catch (const BagFileError& e) {
      throw Error(where + ": cannot write the bag (" + e.message + ")");
    }
    ++frames;
  }

  void finish() {
    if (!writer) throw InvalidArgument(path.string() + ": no frames to write");
    try {
      writer->close();
    } catch (const BagFileError& e) {
      throw Error(path.string() + ": cannot write the bag (" + e.message + ")");
    }
    writer.reset();
    if (target.kind == OutputKind::Replace) {
      std::error_code ec;
      fs::rename(staging, target.path, ec);
      if (ec) throw Error(path.string() + ": cannot move the finished bag into place (" + ec.message() + ")");
    } else {  // a FIFO, a device, standard output: the finished bag copied through
      copyFileThrough(staging, path);
      std::error_code ec;
      fs::remove(staging, ec);
    }
    staging.clear();
    guard.reset();
  }
};

BagWriter::BagWriter(fs::path path, BagWriterOptions options)
    : impl_(std::make_unique<Impl>(std::move(path), std::move(options))) {}
BagWriter::~BagWriter() = default;
void BagWriter::write(const RgbdFrame& frame) { impl_->write(frame); }
std::int64_t BagWriter::framesWritten() const noexcept { return impl_->frames; }
void BagWriter::finish() { impl_->finish(); }

}  // namespace adhuc::bag
