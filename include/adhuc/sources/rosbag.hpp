#pragma once
// ROS 1 bag files as frame sources and as outputs (docs/ros.md):
//
//   bag:FILE.bag[:depth=TOPIC][:color=TOPIC|none][:camera_info=TOPIC][:sync_ms=MS]
//
// Depth: sensor_msgs/Image 16UC1 (millimetres; also mono16) or 32FC1
// (metres, NaN = no reading), or sensor_msgs/CompressedImage in
// compressed_depth_image_transport's "compressedDepth" PNG form. Color
// (optional, registered to depth: the same size): rgb8, bgr8, rgba8, bgra8,
// or a JPEG/PNG CompressedImage. Intrinsics from the first camera_info.
// Topics not named are found from the types and encodings present (several
// candidates: an error listing them). Each depth image is one frame, in
// recorded order, at its header stamp (seconds from the first depth image,
// to the nanosecond); it is paired with the color image whose header stamp
// is nearest, within the tolerance (default half the depth topic's frame
// period). A depth image with no color in the tolerance is skipped and
// counted (BagSource::unpairedFrames), never handed out without its color.
//
// Available when the engine is built with ROS (ADHUC_WITH_ROS, Debian's
// librosbag-dev); otherwise opening a bag is an InvalidArgument saying so.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "adhuc/frame.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::bag {

// Whether this build reads and writes bags.
bool available() noexcept;

struct BagTopics {
  std::string depth;       // empty: found from the bag
  std::string color;       // empty: found from the bag (none found: depth only)
  bool noColor = false;    // color=none: depth only even if the bag has color
  std::string cameraInfo;  // empty: found from the bag
  // Color-depth pairing tolerance in seconds; unset: half the depth period.
  std::optional<double> syncToleranceS;
};

struct BagSpec {
  std::filesystem::path file;
  BagTopics topics;
  // The part after "bag:"; InvalidArgument naming the spec for an unknown
  // key or a bad value.
  static BagSpec parse(const std::string& afterPrefix);
};

class BagSource final : public FrameSource {
 public:
  // DataError naming the file (and topic) for a bag that cannot be read,
  // has no depth or camera_info topic, or whose topics are ambiguous.
  explicit BagSource(const BagSpec& spec);
  ~BagSource() override;
  std::string name() const override;
  const CameraIntrinsics& camera() const override;
  // The topics read (named or found).
  const BagTopics& topics() const noexcept;
  // Depth images skipped so far for want of a color image in the tolerance.
  std::int64_t unpairedFrames() const noexcept;
  // The depth topic's message count (the frames, less those unpaired).
  std::int64_t depthMessages() const noexcept;

 protected:
  std::optional<RgbdFrame> read() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class DepthEncoding {
  Float32Metres,       // 32FC1: the engine's depth exactly
  Uint16Millimetres,   // 16UC1: what openni2_camera publishes; rounded to 1 mm
};

struct BagWriterOptions {
  std::string depthTopic = "/camera/depth/image_raw";
  std::string colorTopic = "/camera/rgb/image_raw";
  std::string cameraInfoTopic = "/camera/depth/camera_info";
  std::string frameId = "camera_depth_optical_frame";
  DepthEncoding depth = DepthEncoding::Float32Metres;
  // LZ4 chunks (rosbag record --lz4): about 60% of the size, read about
  // half as fast (docs/ros.md); false: uncompressed, as rosbag record.
  bool lz4 = false;
  // Header stamp of a frame: startStampNs + its timestampS (to the
  // nanosecond); also the time it is recorded at. Unset: the wall clock
  // at the first frame, in whole seconds.
  std::optional<std::int64_t> startStampNs;
};

// Frames to a bag: depth, camera_info for every frame, color when the
// frames have it (all or none). Written to a staging file and moved into
// place by finish() (docs/formats.md, "Where outputs go": a FIFO, device or
// '-' gets the finished bag copied through); destroyed unfinished, it leaves
// nothing behind. Errors name the output and the frame.
class BagWriter {
 public:
  explicit BagWriter(std::filesystem::path path, BagWriterOptions options = {});
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  void write(const RgbdFrame& frame);
  std::int64_t framesWritten() const noexcept;
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adhuc::bag
