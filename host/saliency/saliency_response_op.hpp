#pragma once
// The saliency response (eq. 1-6) as an operation, shared by its conformance
// test, `adhuc conformance` and its benchmark (see spatial_filter_op.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/saliency/saliency_response.hpp"

namespace adhuc::saliency {

struct ResponseProblem {
  std::string label;
  FrameHistory history{1};
  std::int64_t centreFrame = 0;
  Rect region;
  std::vector<PassThroughWindow> windows;
  GaborTaps temporal;
  GaussianTaps spatial;
  int alphaQ8 = 128;

  ResponseInput input() const {
    return {history, centreFrame, region, windows, temporal, spatial, alphaQ8};
  }
};

struct ResponseOp {
  static constexpr const char* kName = "saliency.response";
  using Problem = ResponseProblem;
  using Output = Image<std::int64_t>;

  static Problem makeProblem(int width, int height, Rect region, double sigma, double tau,
                             int alphaQ8, bool color, std::uint64_t seed);
  // Fixed shapes (1x1, 3x7, 7x3, 641x479, 640x480; regions on every border
  // and corner, one-pixel and empty; alpha 0, 1/2, 1; depth-only; small and
  // large sigma and tau) plus seeded random ones.
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);

  static Output runReference(const Problem& p) { return saliencyResponseReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) {
    return backend.saliencyResponse(p.input());
  }
  // Per region pixel and frame read: depth (4 B) and the channels used
  // (2 B each); per pixel the result (8 B). Frames already on the device are
  // not counted again, so this is the steady-state traffic of one call.
  static double bytesMoved(const Problem& p);
  // Integer multiply-adds: 2 per channel per frame (temporal pair), 2 (2r+1)
  // per plane (spatial), plus the energy.
  static double operations(const Problem& p);
};

}  // namespace adhuc::saliency
