#pragma once
// Local-maximum detection (sec. 3) as an operation, shared by its
// conformance test, `adhuc conformance` and its benchmark.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/saliency/local_maxima.hpp"

namespace adhuc::saliency {

struct LocalMaximaProblem {
  std::string label;
  Image<std::int64_t> response;
  Image<float> depth;
  Rect region;
  PassThroughWindow surface;
  std::int64_t threshold = 0;
  int radius = 5;

  LocalMaximaInput input() const { return {response, depth, region, surface, threshold, radius}; }
};

struct LocalMaximaOp {
  static constexpr const char* kName = "saliency.local_maxima";
  using Problem = LocalMaximaProblem;
  using Output = Image<std::uint8_t>;

  // Responses drawn from few values (plateaus and ties everywhere) or from
  // a smooth random field; depths as in the other problems.
  static Problem makeProblem(int width, int height, Rect region, int radius, bool plateaus,
                             std::uint64_t seed);
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);

  static Output runReference(const Problem& p) { return localMaximaReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) { return backend.localMaxima(p.input()); }
  // Per region pixel: R (8 B) and depth (4 B) read, the flag (1 B) written.
  static double bytesMoved(const Problem& p) { return double(p.region.area()) * 13.0; }
  // Comparisons: (2r + 1)^2 per pixel at most.
  static double operations(const Problem& p) {
    return double(p.region.area()) * double((2 * p.radius + 1) * (2 * p.radius + 1));
  }
};

}  // namespace adhuc::saliency
