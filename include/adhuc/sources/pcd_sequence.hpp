#pragma once
// Point-cloud sources through PCL: a folder of organized PCD clouds (one frame
// each), and PCL's grabber recordings (depth + color as 16/8-bit TIFF pairs,
// or PCL's LZF-compressed .pclzf with an .xml of intrinsics).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/sources/frame_source.hpp"

namespace adhuc::pcd {

struct CloudFrame {
  RgbdFrame frame;  // depth = z of each point (0 where not finite)
  std::size_t finitePoints = 0;
  bool intrinsicsEstimated = false;  // recovered from the points (docs/formats.md)
};

// One organized PCD file: fields x y z, optionally rgb or rgba. Intrinsics are
// fitted to the points by least squares (u = fx x / z + cx, v = fy y / z + cy).
// Throws DataError naming the file (unreadable, not organized, too few points).
CloudFrame readOrganizedPcd(const std::filesystem::path& file);

// A folder of *.pcd files, one frame each, in file-name order; the camera is
// fitted on the first and every later frame must have the same size.
class PcdSequenceSource final : public FrameSource {
 public:
  explicit PcdSequenceSource(const std::filesystem::path& folder);
  std::string name() const override { return folder_.string(); }
  const CameraIntrinsics& camera() const override { return camera_; }

 protected:
  std::optional<RgbdFrame> read() override;

 public:
  std::size_t frameCount() const noexcept { return files_.size(); }

 private:
  std::filesystem::path folder_;
  std::vector<std::filesystem::path> files_;
  CameraIntrinsics camera_;
  std::size_t cursor_ = 0;
};

// PCL grabber recordings: frame_<time>_depth.{tiff,pclzf} with
// frame_<time>_rgb.{tiff,pclzf} (and frame_<time>.xml for .pclzf), in time
// order. TIFF recordings carry no intrinsics: the Kinect defaults (f = 525,
// c = (320, 240)) as in PCL's ImageGrabber.
class GrabberSequenceSource final : public FrameSource {
 public:
  explicit GrabberSequenceSource(const std::filesystem::path& folder);
  std::string name() const override { return folder_.string(); }
  const CameraIntrinsics& camera() const override { return camera_; }

 protected:
  std::optional<RgbdFrame> read() override;

 public:
  std::size_t frameCount() const noexcept { return stems_.size(); }

 private:
  std::filesystem::path folder_;
  std::vector<std::string> stems_;  // "frame_20121214T142255.814212"
  bool lzf_ = false;
  CameraIntrinsics camera_;
  std::size_t cursor_ = 0;
};

}  // namespace adhuc::pcd
