#pragma once
// HOG3D gradient binning (sec. 4) as an operation, shared by its
// conformance test, `adhuc conformance` and its benchmark.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/description/hog3d.hpp"

namespace adhuc::description {

struct Hog3dProblem {
  std::string label;
  saliency::FrameHistory history{1};
  std::vector<SupportRegion> supports;

  Hog3dInput input() const { return {history, supports}; }
};

struct Hog3dBinningOp {
  static constexpr const char* kName = "description.hog3d_binning";
  using Problem = Hog3dProblem;
  using Output = Image<std::int64_t>;

  // `count` supports of random position (some past every frame edge), side
  // and window over a random history of `historyFrames` frames; each
  // support `supportFrames` frames long (0: random, 3 to historyFrames - 2).
  static Problem makeProblem(int width, int height, int count, int minSide, int maxSide, bool color,
                             std::uint64_t seed, int historyFrames = 17, int supportFrames = 0);
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);

  static Output runReference(const Problem& p) { return hog3dBinningReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) {
    return backend.hog3dBinning(p.input());
  }
  // Per support voxel and channel: the sample (2 B) and depth (4 B) read
  // once (neighbours come from cache); per support the row written.
  static double bytesMoved(const Problem& p);
  // Per voxel and channel: 3 differences, |g|^2, the square root (~12
  // steps), 20 dot products (3 multiply-adds + threshold) and 20 votes.
  static double operations(const Problem& p);
};

}  // namespace adhuc::description
