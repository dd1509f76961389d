#pragma once
// Articulated human (and robot) bodies: a skeleton with anthropometric
// proportions, poses for each activity, and the capsules that render it.
#include <string>
#include <vector>

#include "sources/simulator/geometry.hpp"

namespace adhuc::sim {

enum class Activity { Stand, Bend, Clap, Flap, Kick, Walk, Wave };
const char* activityName(Activity a);  // "bend", ... ("stand" for Stand)

struct BodyShape {
  float height = 1.7f;  // metres, children 1.0 to adults 1.9
  float build = 1.0f;   // limb and torso thickness factor, 0.85-1.25
  Rgbf shirt, pants, skin, hair, shoes;
};

// What one player does at one instant: the activity, which side (arm or leg),
// its phase in cycles, amplitude 0-1, and how far into or out of it (0-1
// envelope, for smooth starts and ends).
struct Motion {
  Activity activity = Activity::Stand;
  bool leftSide = false;
  float phase = 0.0f;
  float amplitude = 1.0f;
  float envelope = 1.0f;
  // Leaning on something beside: this arm (0 right, 1 left; -1 none) raised
  // sideways by leanAbd radians, its hand resting on a surface, while the
  // activity leaves that arm free (standing, kicking).
  int leanArm = -1;
  float leanAbd = 0.0f;
};

struct Capsule {
  V3 a, b;
  float radius = 0.0f;
  Rgbf albedo;
};

// The body at ground position `root` (on the floor), facing `yaw` (0: toward
// the camera, i.e. -z), in the given motion; appended to `out`.
void poseBody(const BodyShape& shape, V3 root, float yaw, const Motion& m,
              std::vector<Capsule>& out);

// A Nao-like robot, 0.58 m tall, walking (phase) and moving its arms.
void poseRobot(V3 root, float yaw, float phase, std::vector<Capsule>& out);

}  // namespace adhuc::sim
