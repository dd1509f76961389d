#include "description/hog3d_binning_op.hpp"

#include <random>

#include "conformance/random_frames.hpp"

namespace adhuc::description {

Hog3dProblem Hog3dBinningOp::makeProblem(int width, int height, int count, int minSide, int maxSide,
                                         bool color, std::uint64_t seed, int historyFrames,
                                         int supportFrames) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Problem p;
  const double centre = 1.0 + 5.0 * unit(rng);
  const auto w = saliency::PassThroughWindow::around(centre, 0.4);
  const int frames = historyFrames;
  p.history = conformance::randomHistory(width, height, frames, 40, color, w, seed);
  for (int i = 0; i < count; ++i) {
    SupportRegion s;
    s.side = minSide + int(rng() % std::uint64_t(maxSide - minSide + 1));
    s.frames = 3 + int(rng() % std::uint64_t(frames - 2 - 3 + 1));
    if (supportFrames > 0) s.frames = supportFrames;
    s.firstFrame = 41 + std::int64_t(rng() % std::uint64_t(frames - 2 - s.frames + 1));
    s.x = int(rng() % std::uint64_t(width + s.side)) - s.side / 2 - int(rng() % 3);
    s.y = int(rng() % std::uint64_t(height + s.side)) - s.side / 2 - int(rng() % 3);
    const double delta = i % 5 == 4 ? 10.0 : 0.05 + unit(rng);  // some windows pass every depth
    s.window = saliency::PassThroughWindow::around(centre + 0.2 * (unit(rng) - 0.5), delta);
    p.supports.push_back(s);
  }
  p.label = std::to_string(width) + "x" + std::to_string(height) + " frames, " +
            std::to_string(count) + " supports of side " + std::to_string(minSide) + "-" +
            std::to_string(maxSide) + (color ? "" : ", depth only") + ", seed " +
            std::to_string(seed);
  return p;
}

std::vector<Hog3dProblem> Hog3dBinningOp::conformanceProblems(const conformance::Options& options) {
  std::vector<Problem> problems;
  std::uint64_t seed = options.seed + 11000;
  auto add = [&](int w, int h, int count, int lo, int hi, bool color) {
    problems.push_back(makeProblem(w, h, count, lo, hi, color, seed++));
  };
  add(1, 1, 3, 4, 6, true);  // one-pixel frames: almost every sample is outside
  add(3, 7, 5, 4, 9, true);
  add(7, 3, 5, 4, 9, false);
  add(641, 479, 0, 4, 4, true);    // no support at all
  add(641, 479, 40, 4, 40, true);  // the sizes people at 1-8 m give
  add(640, 480, 40, 4, 40, false);
  add(640, 480, 2, 200, 255, true);  // the largest supports
  add(64, 48, 30, 4, 4, true);       // smallest: one-pixel cells
  // The longest bands: 64 rows x 17 frames of side-255 cells (the OpenCL
  // kernel's per-lane int32 sums go into the cells' bins every 1023 rows).
  problems.push_back(makeProblem(300, 300, 1, 255, 255, true, seed++, 55, 51));
  problems.back().supports[0].x = problems.back().supports[0].y = 20;  // inside, whatever the seed
  std::mt19937_64 rng(options.seed ^ 0x4093dull);
  for (int i = 0; i < options.randomCases; ++i) {
    const int w = 1 + int(rng() % 400), h = 1 + int(rng() % 400);
    const int lo = 4 + int(rng() % 30);
    add(w, h, 1 + int(rng() % 20), lo, lo + int(rng() % 40), rng() % 3 != 0);
  }
  return problems;
}

double Hog3dBinningOp::bytesMoved(const Problem& p) {
  double bytes = 0;
  for (const auto& s : p.supports) bytes += double(s.side) * s.side * s.frames * 2.0 * 6.0;
  return bytes + double(p.supports.size()) * ADHUC_HOG3D_ROW_VALUES * 8.0;
}

double Hog3dBinningOp::operations(const Problem& p) {
  double voxels = 0;
  for (const auto& s : p.supports) voxels += double(s.side) * s.side * s.frames * 2.0;
  return voxels * (3 + 5 + 12 + ADHUC_HOG3D_BINS * 5);
}

}  // namespace adhuc::description
