#pragma once
// The spatial part of the saliency filter, METHOD.md eq. (1)-(3):
//
//   d_s = ( d . f(z; delta) ) * p(x, y; sigma)
//
// d is a channel (intensity or depth), f the pass-through window along depth
// centred on the affiliation region's depth z_h, p a Gaussian. Only the
// region is filtered, and only the region is read: pixels outside it count as
// zero, exactly like pixels that fail the pass-through (the border rule,
// docs/conventions.md). The arithmetic is integer (kernel_abi.h), so both
// backends agree exactly whatever their summation order.
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/image.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::saliency {

// eq. (3) sampled at integer offsets -radius..radius, radius = ceil(3 sigma),
// normalized to sum 1 over the taps (the continuous 1/(2 pi sigma^2) is the
// same normalization in the limit), quantized to Q15 in double so that the
// taps sum to exactly 2^15 (largest remainders, symmetric). The 2D kernel is
// the outer product p(x) p(y).
struct GaussianTaps {
  double sigma = 0.0;
  int radius = 0;
  std::vector<std::int32_t> q15;  // 2 * radius + 1 taps, symmetric, non-negative

  // Throws InvalidArgument unless 0 < sigma and ceil(3 sigma) <= ADHUC_MAX_SPATIAL_RADIUS.
  static GaussianTaps make(double sigma);
  // The invariants both backends rely on; throws InvalidArgument naming the broken one.
  void validate() const;
};

// eq. (2) with the window centred on depth_m: [depth_m - delta, depth_m + delta).
struct PassThroughWindow {
  float nearM = 0.0f;
  float farM = 0.0f;

  // Throws InvalidArgument unless centre and delta are finite and positive.
  static PassThroughWindow around(double centreM, double deltaM);
  bool passes(float zM) const noexcept;  // ADHUC_PASSES_THROUGH
};

struct SpatialFilterInput {
  const Image<std::uint16_t>& channel;  // the samples: intensity 0-255 or depth in mm
  const Image<float>& depth;            // metres, same size; 0, NaN, inf: no measurement
  Rect region;                          // inside the frame; may be empty
  PassThroughWindow window;
  const GaussianTaps& taps;

  // Throws InvalidArgument naming the field that breaks the contract.
  void validate() const;
};

// The CPU reference, written plainly: the definition of the right answer.
Image<std::int32_t> spatialFilterReference(const SpatialFilterInput& input);

// The stage as the pipeline uses it, with the paper's parameters.
class SpatialSaliencyFilter {
 public:
  struct Parameters {
    double sigmaPx = 5.0;  // detection scale sigma, paper sec. IV
    double deltaM = 0.25;  // pass-through half-width delta, paper sec. IV
  };

  SpatialSaliencyFilter();  // the paper's parameters
  explicit SpatialSaliencyFilter(Parameters parameters);
  const Parameters& parameters() const noexcept { return parameters_; }
  const GaussianTaps& taps() const noexcept { return taps_; }

  // Filters `region` of one channel, the window centred on the region's depth z_h.
  Image<std::int32_t> apply(Backend& backend, const Image<std::uint16_t>& channel,
                            const Image<float>& depth, Rect region, double regionDepthM) const;

 private:
  Parameters parameters_;
  GaussianTaps taps_;
};

}  // namespace adhuc::saliency
