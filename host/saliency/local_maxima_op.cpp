#include "saliency/local_maxima_op.hpp"

#include <cmath>
#include <random>

#include "conformance/random_frames.hpp"

namespace adhuc::saliency {

LocalMaximaProblem LocalMaximaOp::makeProblem(int width, int height, Rect region, int radius,
                                              bool plateaus, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Problem p;
  p.region = region;
  p.radius = radius;
  p.surface = PassThroughWindow::around(1.0 + 5.0 * unit(rng), 0.4);
  p.depth = Image<float>(width, height);
  conformance::PixelRandom pixels(seed);  // the per-pixel draws (random_frames.hpp)
  for (auto& z : p.depth.pixels()) z = conformance::randomDepth(pixels, p.surface);
  const int w = std::max(region.width, 0), h = std::max(region.height, 0);
  p.response = Image<std::int64_t>(w, h);
  // Large values near the int64 range the response can reach (< 2^54).
  const double fx = 0.05 + 0.3 * unit(rng), fy = 0.05 + 0.3 * unit(rng);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (plateaus) {
        p.response.at(x, y) = std::int64_t(pixels.below(4)) << 50;
      } else {
        const double v = 2.0 + std::sin(fx * x) * std::cos(fy * y) + 0.01 * pixels.unit();
        p.response.at(x, y) = std::int64_t(v * double(std::int64_t(1) << 51));
      }
    }
  p.threshold = plateaus ? (std::int64_t(1) << 50) : (std::int64_t(1) << 51);
  p.label = std::to_string(width) + "x" + std::to_string(height) + " frame, region " +
            region.toString() + ", radius " + std::to_string(radius) +
            (plateaus ? ", plateaus" : ", smooth") + ", seed " + std::to_string(seed);
  return p;
}

std::vector<LocalMaximaProblem> LocalMaximaOp::conformanceProblems(
    const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed + 9000;
  auto add = [&](int w, int h, Rect r, int radius, bool plateaus) {
    problems.push_back(makeProblem(w, h, r, radius, plateaus, seed++));
  };
  struct Size {
    int w, h;
  };
  for (const Size f : {Size{1, 1}, Size{3, 7}, Size{7, 3}, Size{641, 479}, Size{640, 480}})
    for (const bool plateaus : {true, false}) {
      const int cw = std::min(f.w, 13), ch = std::min(f.h, 11);
      add(f.w, f.h, {0, 0, f.w, f.h}, 5, plateaus);
      add(f.w, f.h, {0, 0, cw, ch}, 5, plateaus);
      add(f.w, f.h, {f.w - cw, f.h - ch, cw, ch}, 5, plateaus);
      add(f.w, f.h, {f.w / 3, f.h / 3, (f.w + 1) / 3, (f.h + 1) / 3}, 1, plateaus);
      add(f.w, f.h, {0, 0, 1, 1}, 5, plateaus);
      add(f.w, f.h, {f.w - 1, f.h - 1, 1, 1}, 0, plateaus);
      add(f.w, f.h, {f.w / 2, f.h / 2, 0, f.h - f.h / 2}, 5, plateaus);
      add(f.w, f.h, {0, 0, std::min(f.w, 80), std::min(f.h, 90)}, 0, plateaus);
      add(f.w, f.h, {0, 0, std::min(f.w, 80), std::min(f.h, 90)}, 31, plateaus);
    }
  std::mt19937_64 rng(options.seed ^ 0x10ca1ull);
  for (int i = 0; i < options.randomCases; ++i) {
    const int w = 1 + int(rng() % 700), h = 1 + int(rng() % 500);
    const int rx = int(rng() % std::uint64_t(w)), ry = int(rng() % std::uint64_t(h));
    const int rw = int(rng() % std::uint64_t(w - rx + 1)),
              rh = int(rng() % std::uint64_t(h - ry + 1));
    add(w, h, {rx, ry, rw, rh}, int(rng() % 12), rng() % 2 == 0);
  }
  return problems;
}

}  // namespace adhuc::saliency
