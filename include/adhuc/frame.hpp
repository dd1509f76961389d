#pragma once
// One registered color-depth frame and its ground truth: what every
// FrameSource yields and every stage consumes.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/image.hpp"

namespace adhuc {

// Pinhole intrinsics of the depth image; color is registered to it (same grid).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fps = 30.0;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  double depthScale = 0.001;  // metres per stored depth unit (ARMI camera.json)

  bool operator==(const CameraIntrinsics&) const = default;
  // Throws InvalidArgument naming the field (`where` prefixes the message)
  // for a value outside a real camera's range: width and height 1-16384, fps
  // 0.1-1000, fx from 0.05 to 100 times the width (fy the height), fy from
  // half to twice fx, the principal point within one image size of the image
  // (cx from -width to 2 width, cy likewise), depth_scale
  // 1e-6 to 1 metres per unit.
  void validate(const std::string& where) const;
};

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};
// Color images are packed R, G, B bytes (what PNG, OpenNI2 and PCL use).
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes");

// Ground truth for one person in one frame (ARMI labels.json frames[].people[]).
struct PersonTruth {
  int id = 0;
  Rect box;                               // pixels
  std::array<double, 3> center{0, 0, 0};  // metres, camera frame (x right, y down, z forward)
  std::optional<double> visible;          // fraction not occluded
  bool operator==(const PersonTruth&) const = default;
};

struct RgbdFrame {
  std::int64_t index = 0;   // frame number within its sequence, from 0
  double timestampS = 0.0;  // seconds from the sequence start
  CameraIntrinsics camera;
  Image<Rgb8> color;                              // empty for a depth-only source
  Image<float> depthM;                            // metres along the optical axis; 0 = no reading
  std::optional<std::vector<PersonTruth>> truth;  // where the source has it

  bool hasColor() const noexcept { return !color.empty(); }
};

}  // namespace adhuc
