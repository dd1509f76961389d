#pragma once
// Small float vector math for the simulator's renderer. World frame = the
// camera's convention (x right, y down, z forward); the floor is y = 0 and
// "up" is -y.
#include <cmath>
#include <cstdint>

namespace adhuc::sim {

inline constexpr float kPi = 3.14159265f;

struct V3 {
  float x = 0, y = 0, z = 0;
  V3 operator+(V3 o) const { return {x + o.x, y + o.y, z + o.z}; }
  V3 operator-(V3 o) const { return {x - o.x, y - o.y, z - o.z}; }
  V3 operator*(float s) const { return {x * s, y * s, z * s}; }
  V3 operator-() const { return {-x, -y, -z}; }
};
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalize(V3 a) {
  const float l = length(a);
  return l > 0 ? a * (1.0f / l) : a;
}

// A rigid transform: p_world = R p + t, R as three columns.
struct Pose {
  V3 cx{1, 0, 0}, cy{0, 1, 0}, cz{0, 0, 1}, t{0, 0, 0};
  V3 apply(V3 p) const { return cx * p.x + cy * p.y + cz * p.z + t; }
  V3 rotate(V3 d) const { return cx * d.x + cy * d.y + cz * d.z; }
  V3 inverseApply(V3 p) const {
    const V3 q = p - t;
    return {dot(cx, q), dot(cy, q), dot(cz, q)};
  }
};

// Rotation about the world's vertical axis (yaw), then about the new x (pitch, + looks down).
inline Pose yawPitch(float yaw, float pitch, V3 t) {
  const float cyw = std::cos(yaw), syw = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  Pose p;
  // yaw about -y (up): turning right is positive
  const V3 right{cyw, 0, -syw}, fwd{syw, 0, cyw}, down{0, 1, 0};
  p.cx = right;
  p.cy = down * cp - fwd * sp;
  p.cz = fwd * cp + down * sp;
  p.t = t;
  return p;
}

struct Rgbf {
  float r = 0, g = 0, b = 0;
};

// Counter-based random numbers: the same value for the same (seed, a, b, c)
// whatever the thread or the order of calls, so rendering can be split.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
inline std::uint64_t hash4(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return mix64(a ^ mix64(b ^ mix64(c ^ mix64(d))));
}
inline float unitFloat(std::uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }

}  // namespace adhuc::sim
