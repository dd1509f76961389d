#include "adhuc/saliency/spatial_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "adhuc/backend.hpp"
#include "adhuc/kernel_abi.h"

namespace adhuc::saliency {

// eq. (3), one axis: exp(-x^2 / (2 sigma^2)), normalized over the taps.
GaussianTaps GaussianTaps::make(double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw InvalidArgument("Gaussian taps: sigma must be positive and finite, got " +
                          std::to_string(sigma));
  const double r = std::ceil(3.0 * sigma);
  if (r > ADHUC_MAX_SPATIAL_RADIUS)
    throw InvalidArgument("Gaussian taps: sigma " + std::to_string(sigma) + " needs radius " +
                          std::to_string(int(r)) + " > ADHUC_MAX_SPATIAL_RADIUS (" +
                          std::to_string(ADHUC_MAX_SPATIAL_RADIUS) + ")");
  GaussianTaps t;
  t.sigma = sigma;
  t.radius = int(r);
  std::vector<double> w(std::size_t(2 * t.radius + 1));
  double sum = 0.0;
  for (int k = -t.radius; k <= t.radius; ++k) {
    w[std::size_t(k + t.radius)] = std::exp(-double(k) * double(k) / (2.0 * sigma * sigma));
    sum += w[std::size_t(k + t.radius)];
  }
  // Quantize to Q15 so the taps sum to exactly 2^15 (a constant image stays
  // constant) by largest remainders, in symmetric pairs: floor every tap, then
  // hand the missing units to the taps with the largest fractional parts, the
  // centre taking the odd one. Every tap is within one unit of w * 2^15, and
  // the table stays symmetric and non-increasing away from the centre.
  const int n = int(w.size()), c = t.radius;
  t.q15.assign(w.size(), 0);
  std::vector<double> frac(w.size());
  std::int64_t missing = ADHUC_TAP_ONE;
  for (int i = 0; i < n; ++i) {
    const double v = w[std::size_t(i)] / sum * ADHUC_TAP_ONE;
    t.q15[std::size_t(i)] = std::int32_t(std::floor(v));
    frac[std::size_t(i)] = v - std::floor(v);
    missing -= t.q15[std::size_t(i)];
  }
  if (missing % 2 != 0) {
    t.q15[std::size_t(c)] += 1;
    missing -= 1;
  }
  std::vector<int> order;  // offsets 1..radius by falling fractional part
  for (int k = 1; k <= t.radius; ++k) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return frac[std::size_t(c + a)] > frac[std::size_t(c + b)];
  });
  for (std::size_t j = 0; missing > 0 && j < order.size(); ++j, missing -= 2) {
    t.q15[std::size_t(c + order[j])] += 1;
    t.q15[std::size_t(c - order[j])] += 1;
  }
  // For wide Gaussians the centre and its neighbours can share one floor; if a
  // neighbour pair got a unit the centre did not, the centre takes both.
  if (t.q15[std::size_t(c)] < t.q15[std::size_t(c + 1)]) {
    t.q15[std::size_t(c + 1)] -= 1;
    t.q15[std::size_t(c - 1)] -= 1;
    t.q15[std::size_t(c)] += 2;
  }
  t.validate();
  return t;
}

void GaussianTaps::validate() const {
  if (radius < 0 || radius > ADHUC_MAX_SPATIAL_RADIUS)
    throw InvalidArgument("Gaussian taps: radius " + std::to_string(radius) + " outside [0, " +
                          std::to_string(ADHUC_MAX_SPATIAL_RADIUS) + "]");
  if (q15.size() != std::size_t(2 * radius + 1))
    throw InvalidArgument("Gaussian taps: " + std::to_string(q15.size()) + " taps for radius " +
                          std::to_string(radius));
  std::int64_t sum = 0;
  for (std::size_t i = 0; i < q15.size(); ++i) {
    if (q15[i] < 0)
      throw InvalidArgument("Gaussian taps: tap " + std::to_string(i) + " is negative");
    if (q15[i] != q15[q15.size() - 1 - i])
      throw InvalidArgument("Gaussian taps: not symmetric at tap " + std::to_string(i));
    sum += q15[i];
  }
  // The int32 bound of the x pass (kernel_abi.h) rests on this.
  if (sum != ADHUC_TAP_ONE)
    throw InvalidArgument("Gaussian taps: sum " + std::to_string(sum) + " != 2^15");
}

// eq. (2): f(z; delta) = H(z - (z_h - delta)) - H(z - (z_h + delta)).
PassThroughWindow PassThroughWindow::around(double centreM, double deltaM) {
  if (!(centreM > 0.0) || !std::isfinite(centreM))
    throw InvalidArgument("pass-through: centre depth must be positive and finite, got " +
                          std::to_string(centreM) + " m");
  if (!(deltaM > 0.0) || !std::isfinite(deltaM))
    throw InvalidArgument("pass-through: delta must be positive and finite, got " +
                          std::to_string(deltaM) + " m");
  return {float(centreM - deltaM), float(centreM + deltaM)};
}

bool PassThroughWindow::passes(float zM) const noexcept {
  return ADHUC_PASSES_THROUGH(zM, nearM, farM);
}

void SpatialFilterInput::validate() const {
  if (channel.width() != depth.width() || channel.height() != depth.height())
    throw InvalidArgument("spatial filter: channel is " + std::to_string(channel.width()) + "x" +
                          std::to_string(channel.height()) + " but depth is " +
                          std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
  if (!channel.contains(region))
    throw InvalidArgument("spatial filter: region " + region.toString() + " is not inside the " +
                          std::to_string(channel.width()) + "x" + std::to_string(channel.height()) +
                          " frame");
  if (std::isnan(window.nearM) || std::isnan(window.farM) || !(window.nearM < window.farM))
    throw InvalidArgument("spatial filter: pass-through window [" + std::to_string(window.nearM) +
                          ", " + std::to_string(window.farM) + ") is empty or NaN");
  taps.validate();
}

Image<std::int32_t> spatialFilterReference(const SpatialFilterInput& in) {
  in.validate();
  const int w = in.region.width, h = in.region.height, r = in.taps.radius;
  Image<std::int32_t> out(std::max(w, 0), std::max(h, 0));
  if (in.region.empty()) return out;

  // eq. (1)-(2): d . f, region only; everything outside the region is zero.
  Image<std::int32_t> masked(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int fx = in.region.x + x, fy = in.region.y + y;
      masked.at(x, y) = in.window.passes(in.depth.at(fx, fy)) ? in.channel.at(fx, fy) : 0;
    }

  // eq. (3), x pass: exact int32 (kernel_abi.h).
  Image<std::int32_t> rows(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int32_t acc = 0;
      for (int k = -r; k <= r; ++k)
        if (x + k >= 0 && x + k < w) acc += in.taps.q15[std::size_t(k + r)] * masked.at(x + k, y);
      rows.at(x, y) = acc;
    }

  // eq. (3), y pass: exact int64, then the one rounding to Q8.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int64_t acc = 0;
      for (int k = -r; k <= r; ++k)
        if (y + k >= 0 && y + k < h)
          acc += std::int64_t(in.taps.q15[std::size_t(k + r)]) * rows.at(x, y + k);
      out.at(x, y) = std::int32_t((acc + ADHUC_SPATIAL_ROUND) >> ADHUC_SPATIAL_SHIFT);
    }
  return out;
}

SpatialSaliencyFilter::SpatialSaliencyFilter() : SpatialSaliencyFilter(Parameters{}) {}

SpatialSaliencyFilter::SpatialSaliencyFilter(Parameters parameters)
    : parameters_(parameters), taps_(GaussianTaps::make(parameters.sigmaPx)) {
  if (!(parameters.deltaM > 0.0) || !std::isfinite(parameters.deltaM))
    throw InvalidArgument("SpatialSaliencyFilter: deltaM must be positive and finite, got " +
                          std::to_string(parameters.deltaM));
}

Image<std::int32_t> SpatialSaliencyFilter::apply(Backend& backend,
                                                 const Image<std::uint16_t>& channel,
                                                 const Image<float>& depth, Rect region,
                                                 double regionDepthM) const {
  return backend.spatialSaliencyFilter(
      {channel, depth, region, PassThroughWindow::around(regionDepthM, parameters_.deltaM), taps_});
}

}  // namespace adhuc::saliency
