#pragma once
// Features: local maxima of the saliency response R on the person's surface
// z = z(x, y, t) inside A_h (METHOD.md sec. 3). The tie rule is in
// kernel_abi.h, so every backend marks the same pixels.
#include <cstdint>

#include "adhuc/image.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::saliency {

struct LocalMaximaInput {
  const Image<std::int64_t>& response;  // region-sized R (saliencyResponse)
  const Image<float>& depth;            // the whole frame at t_c, metres
  Rect region;                          // where `response` lies in the frame
  PassThroughWindow surface;            // the person's depth extent [z_h - s_z/2, z_h + s_z/2)
  std::int64_t threshold;               // R must exceed it (>= 0)
  int radius;                           // suppression window (2 radius + 1)^2, 0..31

  void validate() const;  // throws InvalidArgument naming the field
};

// The CPU reference: region-sized, 1 where a feature is, else 0.
Image<std::uint8_t> localMaximaReference(const LocalMaximaInput& input);

}  // namespace adhuc::saliency
