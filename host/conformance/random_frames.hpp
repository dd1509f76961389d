#pragma once
// Seeded random frame histories for the conformance problems of the
// operations that read a FrameHistory: depths mostly inside a window around a
// centre depth, with NaN, 0, +-inf, other depths and the window's exact edges
// mixed in; samples over the whole range the arithmetic allows (0 to
// ADHUC_MAX_SAMPLE), not only what a camera gives, so the integer bounds are
// exercised.
#include <cstdint>
#include <limits>

#include "adhuc/kernel_abi.h"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::conformance {

// The per-pixel draws of the random frames: SplitMix64 (Steele, Lea and Flood,
// "Fast splittable pseudorandom number generators", OOPSLA 2014), seeded by the
// case's seed. mt19937_64 with std's distributions cost about 10 to 17 ns a
// draw here and made two thirds of a whole conformance run (perf, 2026-12-20);
// this is a few multiplies. The case-level choices (sizes, regions, sigmas)
// stay with mt19937_64.
class PixelRandom {
 public:
  explicit PixelRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1): the top 53 bits.
  double unit() { return double(std::int64_t(next() >> 11)) * 0x1p-53; }
  // Uniform in [0, n), n <= 2^32: the top 32 bits scaled (Lemire's reduction).
  std::uint32_t below(std::uint32_t n) { return scaled(std::uint32_t(next() >> 32), n); }
  // The 32 random bits `bits` scaled to [0, n).
  static std::uint32_t scaled(std::uint32_t bits, std::uint32_t n) {
    return std::uint32_t((std::uint64_t(bits) * n) >> 32);
  }

 private:
  std::uint64_t state_;
};

// One draw a depth: its top 32 bits pick the kind, its low 32 bits the value.
inline float randomDepth(PixelRandom& rng, const saliency::PassThroughWindow& w) {
  const std::uint64_t r = rng.next();
  const double u = double(std::uint32_t(r >> 32)) * 0x1p-32;
  const double v = double(std::uint32_t(r)) * 0x1p-32;
  if (u < 0.60) return float(w.nearM + (w.farM - w.nearM) * v);
  if (u < 0.75) return float(0.3 + 8.7 * v);
  if (u < 0.80) return std::numeric_limits<float>::quiet_NaN();
  if (u < 0.85) return 0.0f;
  if (u < 0.87) return std::numeric_limits<float>::infinity();
  if (u < 0.88) return -std::numeric_limits<float>::infinity();
  if (u < 0.94) return w.nearM;  // passes: H(0) = 1
  return w.farM;                 // does not pass
}

// `frames` consecutive frames from index `first`; around the window `w`.
inline saliency::FrameHistory randomHistory(int width, int height, int frames, std::int64_t first,
                                            bool color, const saliency::PassThroughWindow& w,
                                            std::uint64_t seed) {
  PixelRandom rng(seed);
  saliency::FrameHistory history(frames);
  const bool smooth = seed % 2 == 0;  // half the cases: slowly varying samples (real gradients)
  constexpr std::uint32_t kSamples = ADHUC_MAX_SAMPLE + 1;
  for (int i = 0; i < frames; ++i) {
    saliency::ChannelFrame f;
    f.index = first + i;
    f.depthM = Image<float>(width, height);
    f.depthCm = Image<std::uint16_t>(width, height);
    if (color) f.intensity = Image<std::uint16_t>(width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        f.depthM.at(x, y) = randomDepth(rng, w);
        const std::uint64_t r = rng.next();  // one draw for both samples
        const auto sample = [&](std::uint32_t bits) {
          if (smooth)
            return std::uint16_t(
                std::uint32_t(x * 7 + y * 3 + i * 11 + int(PixelRandom::scaled(bits, 5))) %
                kSamples);
          return std::uint16_t(PixelRandom::scaled(bits, kSamples));
        };
        f.depthCm.at(x, y) = sample(std::uint32_t(r >> 32));
        if (color) f.intensity.at(x, y) = sample(std::uint32_t(r));
      }
    history.push(std::move(f));
  }
  return history;
}

}  // namespace adhuc::conformance
