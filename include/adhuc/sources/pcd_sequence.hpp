#pragma once
// Point-cloud sources: a folder of organized PCD clouds (one frame each, read
// by our own PCD reader), and PCL's grabber recordings (depth + color as 16/8-bit TIFF pairs,
// or PCL's LZF-compressed .pclzf with an .xml of intrinsics).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "adhuc/sources/frame_source.hpp"

namespace adhuc::pcd {

// The points of one PCD v0.7 file (ascii, binary or binary_compressed), row
// by row. Our own reader, not PCL's: PCL's trusts the header and crashed on
// fuzzed files (host/sources/pcd_file.cpp); tests hold the two to the same
// values on files PCL reads safely.
struct PcdCloud {
  int width = 0, height = 0;
  std::vector<float> x, y, z;  // width x height each; NaN where PCL writes NaN
  std::vector<Rgb8> color;     // from an rgb or rgba field; empty without one
};
// Throws DataError naming `where` and what is wrong (a header count the bytes
// do not hold, a value that is not a number, a damaged compressed block, no
// x, y or z).
PcdCloud parsePcd(std::string_view bytes, const std::string& where);
PcdCloud readPcdCloud(const std::filesystem::path& file);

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
