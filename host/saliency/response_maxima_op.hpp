#pragma once
// The saliency response and its local maxima in one backend call
// (Backend::responseAndMaxima, what the features stage runs) as an
// operation, shared by its conformance test, `adhuc conformance` and its
// benchmark. Its output stacks the two results: R's rows, then the flags'.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/saliency/local_maxima.hpp"
#include "saliency/saliency_response_op.hpp"

namespace adhuc::saliency {

struct ResponseMaximaProblem {
  ResponseProblem response;
  PassThroughWindow surface;
  std::int64_t threshold = 0;
  int radius = 5;
  std::string label;
};

struct ResponseMaximaOp {
  static constexpr const char* kName = "saliency.response_maxima";
  using Problem = ResponseMaximaProblem;
  using Output = Image<std::int64_t>;  // width x 2 height: R, then the flags (0 or 1)

  // Every fixed response case and a share of the random ones, each with a
  // surface around its depths, a threshold (0, or one R rarely exceeds) and
  // a suppression radius from 0 to 7.
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);

  static Output stack(const Image<std::int64_t>& response, const Image<std::uint8_t>& maxima);
  static Output runReference(const Problem& p);
  static Output runOn(Backend& backend, const Problem& p);
  static double bytesMoved(const Problem& p) {
    return ResponseOp::bytesMoved(p.response) + double(p.response.region.area()) * 5.0;
  }
  static double operations(const Problem& p) {
    return ResponseOp::operations(p.response) +
           double(p.response.region.area()) * double((2 * p.radius + 1) * (2 * p.radius + 1));
  }
};

}  // namespace adhuc::saliency
