#pragma once
// Seeded random frame histories for the conformance problems of the
// operations that read a FrameHistory: depths mostly inside a window around a
// centre depth, with NaN, 0, +-inf, other depths and the window's exact edges
// mixed in; samples over the whole range the arithmetic allows (0 to
// ADHUC_MAX_SAMPLE), not only what a camera gives, so the integer bounds are
// exercised.
#include <cstdint>
#include <limits>
#include <random>

#include "adhuc/kernel_abi.h"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::conformance {

inline float randomDepth(std::mt19937_64& rng, const saliency::PassThroughWindow& w) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u = unit(rng);
  if (u < 0.60) return float(w.nearM + (w.farM - w.nearM) * unit(rng));
  if (u < 0.75) return float(0.3 + 8.7 * unit(rng));
  if (u < 0.80) return std::numeric_limits<float>::quiet_NaN();
  if (u < 0.85) return 0.0f;
  if (u < 0.87) return std::numeric_limits<float>::infinity();
  if (u < 0.88) return -std::numeric_limits<float>::infinity();
  if (u < 0.94) return w.nearM;
  return w.farM;
}

// `frames` consecutive frames from index `first`; around the window `w`.
inline saliency::FrameHistory randomHistory(int width, int height, int frames, std::int64_t first,
                                            bool color, const saliency::PassThroughWindow& w,
                                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  saliency::FrameHistory history(frames);
  const bool smooth = seed % 2 == 0;  // half the cases: slowly varying samples (real gradients)
  for (int i = 0; i < frames; ++i) {
    saliency::ChannelFrame f;
    f.index = first + i;
    f.depthM = Image<float>(width, height);
    f.depthCm = Image<std::uint16_t>(width, height);
    if (color) f.intensity = Image<std::uint16_t>(width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        f.depthM.at(x, y) = randomDepth(rng, w);
        const auto sample = [&] {
          if (smooth)
            return std::uint16_t((x * 7 + y * 3 + i * 11 + int(rng() % 5)) %
                                 (ADHUC_MAX_SAMPLE + 1));
          return std::uint16_t(rng() % (ADHUC_MAX_SAMPLE + 1));
        };
        f.depthCm.at(x, y) = sample();
        if (color) f.intensity.at(x, y) = sample();
      }
    history.push(std::move(f));
  }
  return history;
}

}  // namespace adhuc::conformance
