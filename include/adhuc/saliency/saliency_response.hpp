#pragma once
// The saliency response of METHOD.md eq. (1)-(6) inside one affiliation
// region:
//
//   R = (1 - alpha) |i_st|^2 + alpha |d_st|^2,   c_st = ((c . f) * p) * g
//
// f the pass-through window along depth (eq. 2), p the spatial Gaussian
// (eq. 3), g the complex temporal Gabor (eq. 4-5). The filters are linear and
// separable, so the engine runs the temporal one first, on the masked samples
// of each frame (each frame masked with that frame's window), then the
// Gaussian on the even and odd results: the same response as the paper's
// order, with one frame's data read once per output instead of one spatial
// pass kept per frame (docs/features.md). Arithmetic: kernel_abi.h.
#include <cstdint>
#include <vector>

#include "adhuc/image.hpp"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc::saliency {

// eq. (5): g(t) = 1/(sqrt(2 pi) tau) exp(-t^2 / (2 tau^2)) exp(i 2 pi omega t)
// at integer frame offsets -radius..radius, radius = ceil(3 tau). The
// envelope is normalized over the taps, then the even (cos) and odd (sin)
// halves are quantized to Q15. The even taps are made to sum to exactly 0:
// a still scene gives no response (the continuous even filter's DC gain is
// exp(-2 pi^2 (omega tau)^2) = 8e-4 at omega tau = 0.6, below one Q15 unit
// per tap).
struct GaborTaps {
  double tau = 0.0;
  double omega = 0.0;  // cycles per frame
  int radius = 0;
  std::vector<std::int32_t> even;  // 2 radius + 1, symmetric, sums to 0
  std::vector<std::int32_t> odd;   // 2 radius + 1, antisymmetric

  // omegaTau = omega * tau, 0.6 in the paper. Throws InvalidArgument.
  static GaborTaps make(double tau, double omegaTau = 0.6);
  void validate() const;
};

struct ResponseInput {
  const FrameHistory& history;
  std::int64_t centreFrame;  // t_c: the response is for this frame
  Rect region;               // A_h's image box at t_c, inside the frame; may be empty
  // One pass-through window per frame t_c - radius .. t_c + radius (that
  // frame's z_h +- delta), in that order.
  std::vector<PassThroughWindow> windows;
  const GaborTaps& temporal;
  const GaussianTaps& spatial;
  int alphaQ8;  // alpha in 1/256 (0-256); 256 for depth-only input

  // Throws InvalidArgument naming the field that breaks the contract.
  void validate() const;
};

// The CPU reference: region-sized R, in Q24 of sample units times 256
// (kernel_abi.h). Frames needed: t_c - radius .. t_c + radius.
Image<std::int64_t> saliencyResponseReference(const ResponseInput& input);

}  // namespace adhuc::saliency
