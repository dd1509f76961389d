#pragma once
// Constructed depth frames for the localizer's tests: a floor seen by a
// pitched camera, with boxes and upright cylinders (person-sized, curved like
// a body) ray-cast into it.
#include <cmath>

#include "adhuc/frame.hpp"

namespace constructed {

using adhuc::Image;
using adhuc::RgbdFrame;

// Pixel (x, y)'s camera ray (its camera z is 1, so the ray parameter is the
// depth) in a level frame (y down) of a camera pitched down by `pitchDeg`.
struct LevelRay {
  float x, y, z;
};
inline LevelRay levelRay(const RgbdFrame& f, int x, int y, float pitchDeg) {
  const float p = pitchDeg * float(M_PI) / 180.0f;
  const float rx = float((x - f.camera.cx) / f.camera.fx),
              ry = float((y - f.camera.cy) / f.camera.fy);
  return {rx, ry * std::cos(p) + std::sin(p), -ry * std::sin(p) + std::cos(p)};
}

// A floor seen by a camera `height` m above it, pitched down by `pitchDeg`,
// with an upright cylinder 0.5 m across and 1.7 m tall (person-sized, curved
// like a body) standing 3 m ahead.
inline RgbdFrame floorScene(float height, float pitchDeg, bool withObject) {
  RgbdFrame f;
  f.depthM = Image<float>(f.camera.width, f.camera.height, 0.0f);
  for (int y = 0; y < f.camera.height; ++y)
    for (int x = 0; x < f.camera.width; ++x) {
      const auto [rx, ly, lz] = levelRay(f, x, y, pitchDeg);
      float t = ly > 1e-4f ? height / ly : 1e9f;  // floor at level y = height
      if (withObject) {  // x^2 + (z - 3)^2 = 0.25^2 along the ray (rx, ly, lz) t
        const float a = rx * rx + lz * lz, b = -6.0f * lz, c = 9.0f - 0.0625f;
        const float disc = b * b - 4 * a * c;
        if (disc >= 0) {
          const float to = (-b - std::sqrt(disc)) / (2 * a), oy = ly * to;
          if (to > 0 && oy > height - 1.7f && oy < height && to < t) t = to;
        }
      }
      if (t < 20) f.depthM.at(x, y) = t;  // depth = ray parameter, since the camera ray has z = 1
    }
  return f;
}

// An axis-aligned box in the level frame of `furnishedScene` (y down, the
// floor at y = camera height, z ahead).
struct LevelBox {
  float x0, x1, y0, y1, z0, z1;
};

// The ray parameter where the ray (rx, ly, lz) from the camera first enters
// the box, or a large value (slab method).
inline float enterBox(float rx, float ly, float lz, const LevelBox& b) {
  float t0 = 0, t1 = 1e9f;
  const float d[3] = {rx, ly, lz}, lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-9f) {
      if (0 < lo[a] || 0 > hi[a]) return 1e9f;
      continue;
    }
    float ta = lo[a] / d[a], tb = hi[a] / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t0 > 0 ? t0 : 1e9f;
}

// The ray parameter where the ray (rx, ly, lz) from the camera first meets
// the upright cylinder (x - cx)^2 + (z - cz)^2 = r^2 between levels y0 < y1
// (y down), or a large value.
inline float enterCylinder(float rx, float ly, float lz, float cx, float cz, float r, float y0,
                           float y1) {
  const float a = rx * rx + lz * lz, b = -2.0f * (cx * rx + cz * lz), c = cx * cx + cz * cz - r * r;
  const float disc = b * b - 4 * a * c;
  if (disc < 0) return 1e9f;
  const float t = (-b - std::sqrt(disc)) / (2 * a), y = ly * t;
  return t > 0 && y > y0 && y < y1 ? t : 1e9f;
}

}  // namespace constructed
