#pragma once
// The description of the spatial saliency filter as an operation, shared by
// its conformance test, `adhuc conformance` and its benchmark (after
// CLBlast's routine descriptions): how to make inputs, how to run the
// reference and a backend, and how many bytes and operations one run moves.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/conformance.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::saliency {

struct SpatialFilterProblem {
  std::string label;
  Image<std::uint16_t> channel;
  Image<float> depth;
  Rect region;
  PassThroughWindow window;
  GaussianTaps taps;

  SpatialFilterInput input() const { return {channel, depth, region, window, taps}; }
};

struct SpatialFilterOp {
  static constexpr const char* kName = "saliency.spatial_filter";
  using Problem = SpatialFilterProblem;
  using Output = Image<std::int32_t>;

  // A seeded random frame: depth mostly inside a window around a random z_h,
  // with NaN, 0, +-inf, outside depths and the window's exact edges mixed in;
  // samples over the full 16-bit range, 8-bit intensity or depth in mm.
  static Problem makeProblem(int width, int height, Rect region, double sigma, std::uint64_t seed);
  // Fixed shapes (1x1, 3x7, 7x3, 641x479, 640x480; regions on every border and
  // corner, one-pixel and empty regions; small and large sigma) plus seeded
  // random ones.
  static std::vector<Problem> conformanceProblems(const conformance::Options& options);

  static Output runReference(const Problem& p) { return spatialFilterReference(p.input()); }
  static Output runOn(Backend& backend, const Problem& p) {
    return backend.spatialSaliencyFilter(p.input());
  }
  // The traffic no implementation can avoid: per region pixel, the sample
  // (2 B) and depth (4 B) read and the result (4 B) written.
  static double bytesMoved(const Problem& p) { return double(p.region.area()) * (2 + 4 + 4); }
  // Integer multiply-adds: (2r + 1) per pixel in each pass.
  static double operations(const Problem& p) {
    return double(p.region.area()) * 2.0 * double(2 * p.taps.radius + 1);
  }
};

}  // namespace adhuc::saliency
