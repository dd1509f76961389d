#include "saliency/saliency_response_op.hpp"

#include <random>

#include "conformance/random_frames.hpp"

namespace adhuc::saliency {

ResponseProblem ResponseOp::makeProblem(int width, int height, Rect region, double sigma,
                                        double tau, int alphaQ8, bool color, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Problem p;
  p.temporal = GaborTaps::make(tau);
  p.spatial = GaussianTaps::make(sigma);
  p.alphaQ8 = color ? alphaQ8 : ADHUC_ALPHA_ONE;
  const int frames = 2 * p.temporal.radius + 1;
  const double centre = 1.0 + 5.0 * unit(rng);
  const PassThroughWindow w = PassThroughWindow::around(centre, 0.25);
  p.history = conformance::randomHistory(width, height, frames + 2, 100, color, w, seed);
  p.centreFrame = 100 + 1 + p.temporal.radius;
  p.region = region;
  for (int i = 0; i < frames; ++i)  // each frame's window moves a little
    p.windows.push_back(PassThroughWindow::around(centre + 0.1 * (unit(rng) - 0.5), 0.25));
  p.label = std::to_string(width) + "x" + std::to_string(height) + " frames, region " +
            region.toString() + ", sigma " + std::to_string(sigma).substr(0, 5) + ", tau " +
            std::to_string(tau).substr(0, 4) + ", alpha " + std::to_string(p.alphaQ8) + "/256" +
            (color ? "" : ", depth only") + ", seed " + std::to_string(seed);
  return p;
}

std::vector<ResponseProblem> ResponseOp::conformanceProblems(const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed + 7000;
  auto add = [&](int w, int h, Rect r, double sigma = 5.0, double tau = 3.0, int alpha = 128,
                 bool color = true) {
    problems.push_back(makeProblem(w, h, r, sigma, tau, alpha, color, seed++));
  };
  struct Size {
    int w, h;
  };
  for (const Size f : {Size{1, 1}, Size{3, 7}, Size{7, 3}, Size{641, 479}, Size{640, 480}}) {
    const int cw = std::min(f.w, 13), ch = std::min(f.h, 11);
    const int sw = std::min(f.w, 5), sh = std::min(f.h, 5);
    const bool big = f.w > 100;
    const Rect person{f.w / 3, f.h / 5, (f.w + 2) / 3, (3 * f.h + 4) / 5};  // a person-sized box
    add(f.w, f.h, big ? person : Rect{0, 0, f.w, f.h});
    if (f.w == 640) add(f.w, f.h, {0, 0, f.w, f.h});  // the whole-frame detector's case
    add(f.w, f.h, {0, 0, sw, f.h});
    add(f.w, f.h, {f.w - sw, 0, sw, f.h});
    add(f.w, f.h, {0, 0, f.w, sh});
    add(f.w, f.h, {0, f.h - sh, f.w, sh});
    add(f.w, f.h, {0, 0, cw, ch});
    add(f.w, f.h, {f.w - cw, f.h - ch, cw, ch});
    add(f.w, f.h, {0, 0, 1, 1});
    add(f.w, f.h, {f.w - 1, f.h - 1, 1, 1});
    add(f.w, f.h, {f.w / 2, f.h / 2, 0, f.h - f.h / 2});
    add(f.w, f.h, {f.w / 2, f.h / 2, f.w - f.w / 2, 0});
    add(f.w, f.h, {0, 0, std::min(f.w, 61), std::min(f.h, 67)}, 5.0, 3.0, 0);    // intensity only
    add(f.w, f.h, {0, 0, std::min(f.w, 61), std::min(f.h, 67)}, 5.0, 3.0, 256);  // depth only
    add(f.w, f.h, {0, 0, std::min(f.w, 61), std::min(f.h, 67)}, 5.0, 3.0, 256, false);
    add(f.w, f.h, {0, 0, std::min(f.w, 45), std::min(f.h, 47)}, 0.3, 1.0);
    add(f.w, f.h, {0, 0, std::min(f.w, 45), std::min(f.h, 47)}, 12.3, 0.4);
    add(f.w, f.h, {0, 0, std::min(f.w, 45), std::min(f.h, 47)}, 42.0, 10.0);
  }
  std::mt19937_64 rng(options.seed ^ 0x7e5907a1ull);
  for (int i = 0; i < options.randomCases; ++i) {
    const int w = 1 + int(rng() % 300), h = 1 + int(rng() % 300);
    const int rx = int(rng() % std::uint64_t(w)), ry = int(rng() % std::uint64_t(h));
    const int rw = int(rng() % std::uint64_t(w - rx + 1)),
              rh = int(rng() % std::uint64_t(h - ry + 1));
    const double sigma = 0.3 + double(rng() % 1000) / 1000.0 * 14.7;
    const double tau = 0.4 + double(rng() % 1000) / 1000.0 * 5.0;
    const int alpha = int(rng() % 257);
    add(w, h, {rx, ry, rw, rh}, sigma, tau, alpha, rng() % 4 != 0);
  }
  return problems;
}

double ResponseOp::bytesMoved(const Problem& p) {
  const double frames = double(2 * p.temporal.radius + 1);
  const int channels = (p.alphaQ8 != ADHUC_ALPHA_ONE) + (p.alphaQ8 != 0);
  return double(p.region.area()) * (frames * (4.0 + 2.0 * channels) + 8.0);
}

double ResponseOp::operations(const Problem& p) {
  const double frames = double(2 * p.temporal.radius + 1);
  const int channels = (p.alphaQ8 != ADHUC_ALPHA_ONE) + (p.alphaQ8 != 0);
  return double(p.region.area()) * channels *
         (2.0 * frames + 2.0 * 2.0 * double(2 * p.spatial.radius + 1) + 3.0);
}

}  // namespace adhuc::saliency
