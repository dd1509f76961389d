#include "adhuc/saliency/saliency_response.hpp"

#include <cmath>
#include <numbers>

#include "adhuc/kernel_abi.h"

namespace adhuc::saliency {

GaborTaps GaborTaps::make(double tau, double omegaTau) {
  if (!(tau > 0.0) || !std::isfinite(tau))
    throw InvalidArgument("Gabor taps: tau must be positive and finite, got " +
                          std::to_string(tau));
  if (!(omegaTau > 0.0) || !std::isfinite(omegaTau))
    throw InvalidArgument("Gabor taps: omega * tau must be positive and finite, got " +
                          std::to_string(omegaTau));
  const double r = std::ceil(3.0 * tau);
  if (r > ADHUC_MAX_TEMPORAL_RADIUS)
    throw InvalidArgument("Gabor taps: tau " + std::to_string(tau) + " needs radius " +
                          std::to_string(int(r)) + " > ADHUC_MAX_TEMPORAL_RADIUS (" +
                          std::to_string(ADHUC_MAX_TEMPORAL_RADIUS) + ")");
  GaborTaps g;
  g.tau = tau;
  g.omega = omegaTau / tau;
  g.radius = int(r);
  const int n = 2 * g.radius + 1;
  // eq. (5): Gaussian envelope (normalized over the taps, like eq. (3)'s).
  std::vector<double> envelope(static_cast<std::size_t>(n));
  double sum = 0.0;
  for (int k = -g.radius; k <= g.radius; ++k)
    sum += envelope[std::size_t(k + g.radius)] = std::exp(-double(k * k) / (2.0 * tau * tau));
  g.even.assign(std::size_t(n), 0);
  g.odd.assign(std::size_t(n), 0);
  for (int k = -g.radius; k <= g.radius; ++k) {
    const double e = envelope[std::size_t(k + g.radius)] / sum * ADHUC_TAP_ONE;
    const double phase = 2.0 * std::numbers::pi * g.omega * double(k);
    g.even[std::size_t(k + g.radius)] = std::int32_t(std::lround(e * std::cos(phase)));
    g.odd[std::size_t(k + g.radius)] = std::int32_t(std::lround(e * std::sin(phase)));
  }
  // Rounding keeps the even taps symmetric and the odd ones antisymmetric;
  // the centre tap takes the even taps' DC residue.
  std::int64_t dc = 0;
  for (const auto t : g.even) dc += t;
  g.even[std::size_t(g.radius)] -= std::int32_t(dc);
  g.validate();
  return g;
}

void GaborTaps::validate() const {
  const std::size_t n = std::size_t(2 * radius + 1);
  if (radius < 0 || radius > ADHUC_MAX_TEMPORAL_RADIUS || even.size() != n || odd.size() != n)
    throw InvalidArgument("Gabor taps: radius " + std::to_string(radius) + " with " +
                          std::to_string(even.size()) + " even and " + std::to_string(odd.size()) +
                          " odd taps");
  std::int64_t dc = 0, absSum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (even[i] != even[n - 1 - i] || odd[i] != -odd[n - 1 - i])
      throw InvalidArgument("Gabor taps: symmetry broken at tap " + std::to_string(i));
    dc += even[i];
    absSum = std::max<std::int64_t>(absSum, std::int64_t(std::abs(even[i])) + std::abs(odd[i]));
  }
  if (dc != 0) throw InvalidArgument("Gabor taps: even taps sum to " + std::to_string(dc));
  // The int32 bound of the temporal sum (kernel_abi.h): sum |tap| < 2^16.
  std::int64_t sumEven = 0, sumOdd = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sumEven += std::abs(even[i]);
    sumOdd += std::abs(odd[i]);
  }
  if (sumEven >= (1 << 16) || sumOdd >= (1 << 16))
    throw InvalidArgument("Gabor taps: sum of |taps| too large for int32 accumulation");
}

void ResponseInput::validate() const {
  temporal.validate();
  spatial.validate();
  if (alphaQ8 < 0 || alphaQ8 > ADHUC_ALPHA_ONE)
    throw InvalidArgument("saliency response: alpha " + std::to_string(alphaQ8) +
                          "/256 outside [0, 256]");
  if (windows.size() != std::size_t(2 * temporal.radius + 1))
    throw InvalidArgument("saliency response: " + std::to_string(windows.size()) +
                          " pass-through windows for " + std::to_string(2 * temporal.radius + 1) +
                          " temporal taps");
  for (const auto& w : windows)
    if (std::isnan(w.nearM) || std::isnan(w.farM) || !(w.nearM < w.farM))
      throw InvalidArgument("saliency response: a pass-through window is empty or NaN");
  if (!history.holds(centreFrame - temporal.radius, centreFrame + temporal.radius))
    throw InvalidArgument("saliency response: frames " +
                          std::to_string(centreFrame - temporal.radius) + "-" +
                          std::to_string(centreFrame + temporal.radius) + " are not all held");
  if (!history.at(centreFrame).depthM.contains(region))
    throw InvalidArgument("saliency response: region " + region.toString() + " is not inside the " +
                          std::to_string(history.width()) + "x" + std::to_string(history.height()) +
                          " frame");
  if (alphaQ8 != ADHUC_ALPHA_ONE && !history.hasColor())
    throw InvalidArgument("saliency response: alpha < 1 needs intensity, and the frames have none");
}

namespace {

// Rounds an exact temporal sum to Q4 (kernel_abi.h).
std::int32_t toQ4(std::int32_t v) { return (v + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT; }

// eq. (3) on one Q4 plane, zero outside the region: x pass int32, y pass
// int64, one rounding (the spatial filter's arithmetic).
Image<std::int32_t> gaussian(const Image<std::int32_t>& in, const GaussianTaps& taps) {
  const int w = in.width(), h = in.height(), r = taps.radius;
  Image<std::int32_t> rows(w, h), out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int32_t acc = 0;
      for (int k = -r; k <= r; ++k)
        if (x + k >= 0 && x + k < w) acc += taps.q15[std::size_t(k + r)] * in.at(x + k, y);
      rows.at(x, y) = acc;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int64_t acc = 0;
      for (int k = -r; k <= r; ++k)
        if (y + k >= 0 && y + k < h)
          acc += std::int64_t(taps.q15[std::size_t(k + r)]) * rows.at(x, y + k);
      out.at(x, y) = std::int32_t((acc + ADHUC_SPATIAL_ROUND) >> ADHUC_SPATIAL_SHIFT);
    }
  return out;
}

}  // namespace

Image<std::int64_t> saliencyResponseReference(const ResponseInput& in) {
  in.validate();
  const int w = std::max(in.region.width, 0), h = std::max(in.region.height, 0);
  Image<std::int64_t> out(w, h);
  if (in.region.empty()) return out;
  const int rt = in.temporal.radius;
  const bool intensity = in.alphaQ8 != ADHUC_ALPHA_ONE;
  const bool depth = in.alphaQ8 != 0;

  // eq. (1)-(2) and (4)-(5): masked samples of each frame, temporal sums.
  enum { kIntensityEven, kIntensityOdd, kDepthEven, kDepthOdd };
  std::vector<Image<std::int32_t>> planes(4, Image<std::int32_t>(w, h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int32_t ie = 0, io = 0, de = 0, d0 = 0;
      for (int i = 0; i <= 2 * rt; ++i) {
        const ChannelFrame& f = in.history.at(in.centreFrame - rt + i);
        const int fx = in.region.x + x, fy = in.region.y + y;
        if (!in.windows[std::size_t(i)].passes(f.depthM.at(fx, fy))) continue;
        const std::int32_t ce = in.temporal.even[std::size_t(i)];
        const std::int32_t co = in.temporal.odd[std::size_t(i)];
        if (intensity) {
          const std::int32_t s = f.intensity.at(fx, fy);
          ie += ce * s;
          io += co * s;
        }
        if (depth) {
          const std::int32_t s = f.depthCm.at(fx, fy);
          de += ce * s;
          d0 += co * s;
        }
      }
      planes[kIntensityEven].at(x, y) = toQ4(ie);
      planes[kIntensityOdd].at(x, y) = toQ4(io);
      planes[kDepthEven].at(x, y) = toQ4(de);
      planes[kDepthOdd].at(x, y) = toQ4(d0);
    }

  // eq. (3) on each plane, then eq. (6).
  for (auto& p : planes) p = gaussian(p, in.spatial);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto sq = [&](int plane) {
        const std::int64_t v = planes[std::size_t(plane)].at(x, y);
        return v * v;
      };
      const std::int64_t ei = sq(kIntensityEven) + sq(kIntensityOdd);
      const std::int64_t ed = sq(kDepthEven) + sq(kDepthOdd);
      out.at(x, y) =
          std::int64_t(ADHUC_ALPHA_ONE - in.alphaQ8) * ei + std::int64_t(in.alphaQ8) * ed;
    }
  return out;
}

}  // namespace adhuc::saliency
