#pragma once
// Ray casting of the scene into an ideal color-depth image, then a
// Kinect-like sensor model (docs/simulator.md).
#include <cstdint>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/sources/simulator.hpp"
#include "sources/simulator/body.hpp"

namespace adhuc::sim {

struct Box {
  V3 lo, hi;
  Rgbf albedo;
  int screen = -1;  // >= 0: the face toward the camera (z = lo.z) shows animated screen `screen`
};

struct Room {
  float halfWidth = 3.5f, backZ = 7.0f, height = 2.8f;
};

struct SceneFrame {
  Pose camera;  // world from camera
  Room room;
  std::vector<Box> boxes;
  std::vector<Capsule> capsules;
  std::vector<int> owner;  // per capsule: person index (0..7), or kRobot
  std::int64_t frame = 0;
  float illumination = 1.0f;  // global light gain
};

struct SensorModel {
  bool noise = true;
  float minDepthM = 0.5f, maxDepthM = 8.0f;  // Kinect v1 operating range
};

struct PersonPixels {
  std::int64_t visible = 0, covered = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  double sx = 0, sy = 0, sz = 0;  // sum of visible points, camera frame
};

// Renders one frame into `out` (color and depthM sized to the camera), the
// per-person pixel statistics of the ideal (noise-free) image and, if
// `objects` is given, what each pixel shows (sim::ObjectLabel). Two threads.
void render(const SceneFrame& scene, const CameraIntrinsics& cam, const SensorModel& sensor,
            std::uint64_t seed, RgbdFrame& out, std::vector<PersonPixels>& people,
            Image<std::int8_t>* objects = nullptr);

}  // namespace adhuc::sim
