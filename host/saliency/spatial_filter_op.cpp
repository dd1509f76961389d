#include "saliency/spatial_filter_op.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "conformance/random_frames.hpp"

namespace adhuc::saliency {

SpatialFilterProblem SpatialFilterOp::makeProblem(int width, int height, Rect region, double sigma,
                                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double centre = 1.0 + 5.0 * unit(rng);  // people stand 1-6 m away
  Problem p{"",     Image<std::uint16_t>(width, height),     Image<float>(width, height),
            region, PassThroughWindow::around(centre, 0.25), GaussianTaps::make(sigma)};
  const int sampleKind = int(seed % 3);  // 0: full 16-bit, 1: 8-bit intensity, 2: depth in mm
  conformance::PixelRandom pixels(seed);  // the per-pixel draws (random_frames.hpp)
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float z = conformance::randomDepth(pixels, p.window);
      p.depth.at(x, y) = z;
      std::uint16_t s;
      if (sampleKind == 0)
        s = std::uint16_t(pixels.next() >> 48);
      else if (sampleKind == 1)
        s = std::uint16_t(pixels.next() >> 56);
      else
        s = std::isfinite(z) && z > 0 ? std::uint16_t(std::min(65535.0, std::round(z * 1000.0)))
                                      : 0;
      p.channel.at(x, y) = s;
    }
  p.label = std::to_string(width) + "x" + std::to_string(height) + " frame, region " +
            region.toString() + ", sigma " + std::to_string(sigma).substr(0, 5) + ", seed " +
            std::to_string(seed);
  return p;
}

std::vector<SpatialFilterProblem> SpatialFilterOp::conformanceProblems(
    const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed;
  auto add = [&](int w, int h, Rect r, double sigma) {
    problems.push_back(makeProblem(w, h, r, sigma, seed++));
  };
  struct Size {
    int w, h;
  };
  for (const Size f : {Size{1, 1}, Size{3, 7}, Size{7, 3}, Size{641, 479}, Size{640, 480}}) {
    const int cw = std::min(f.w, 13), ch = std::min(f.h, 11);
    const int sw = std::min(f.w, 5), sh = std::min(f.h, 5);
    add(f.w, f.h, {0, 0, f.w, f.h}, 5.0);        // the whole frame
    add(f.w, f.h, {0, 0, sw, f.h}, 5.0);         // left border
    add(f.w, f.h, {f.w - sw, 0, sw, f.h}, 5.0);  // right border
    add(f.w, f.h, {0, 0, f.w, sh}, 5.0);         // top border
    add(f.w, f.h, {0, f.h - sh, f.w, sh}, 5.0);  // bottom border
    add(f.w, f.h, {0, 0, cw, ch}, 5.0);          // the four corners
    add(f.w, f.h, {f.w - cw, 0, cw, ch}, 5.0);
    add(f.w, f.h, {0, f.h - ch, cw, ch}, 5.0);
    add(f.w, f.h, {f.w - cw, f.h - ch, cw, ch}, 5.0);
    add(f.w, f.h, {f.w / 3, f.h / 3, (f.w + 1) / 3, (f.h + 1) / 3}, 5.0);  // interior
    add(f.w, f.h, {0, 0, 1, 1}, 5.0);                                      // one pixel
    add(f.w, f.h, {f.w - 1, f.h - 1, 1, 1}, 5.0);
    add(f.w, f.h, {f.w / 2, f.h / 2, 0, f.h - f.h / 2}, 5.0);  // empty
    add(f.w, f.h, {f.w / 2, f.h / 2, f.w - f.w / 2, 0}, 5.0);
    for (double sigma : {0.3, 1.7, 12.3, 42.0})  // radius 1 to 126
      add(f.w, f.h, {0, 0, f.w, f.h}, sigma);
  }
  // The passes' int32 bounds (spatial_filter.cl) at their limit: every
  // sample 65535 and every depth passing, a small and the largest support.
  for (double sigma : {5.0, 42.0}) {
    Problem p = makeProblem(64, 48, {0, 0, 64, 48}, sigma, seed++);
    const float inside = float(0.5 * (p.window.nearM + p.window.farM));
    for (std::size_t i = 0; i < p.channel.pixelCount(); ++i) {
      p.channel.data()[i] = 65535;
      p.depth.data()[i] = inside;
    }
    p.label = "64x48 frame, every sample 65535 and passing, sigma " +
              std::to_string(sigma).substr(0, 4);
    problems.push_back(std::move(p));
  }
  std::mt19937_64 rng(options.seed ^ 0x5a17e5a17e5ull);
  for (int i = 0; i < options.randomCases; ++i) {
    const int w = 1 + int(rng() % 700), h = 1 + int(rng() % 500);
    const int rx = int(rng() % std::uint64_t(w)), ry = int(rng() % std::uint64_t(h));
    const int rw = int(rng() % std::uint64_t(w - rx + 1)),
              rh = int(rng() % std::uint64_t(h - ry + 1));
    const double sigma = 0.3 + double(rng() % 1000) / 1000.0 * 14.7;
    add(w, h, {rx, ry, rw, rh}, sigma);
  }
  return problems;
}

}  // namespace adhuc::saliency
