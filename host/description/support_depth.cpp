#include "adhuc/description/support_depth.hpp"

#include <cmath>
#include <string>

#include "adhuc/error.hpp"

namespace adhuc::description {

// eq. (7)
bool depthAffiliated(float zM, double zh, double sz) noexcept {
  if (!std::isfinite(zM) || !(zM > 0.0f)) return false;
  return double(zM) >= zh - sz / 2.0 && double(zM) <= zh + sz / 2.0;
}

// eq. (8) support depth
double supportDepth(std::span<const float> depths, double zh, double sz) {
  if (depths.empty()) throw InvalidArgument("support depth: tau must be >= 1");
  if (!std::isfinite(zh) || !std::isfinite(sz) || !(sz >= 0.0))
    throw InvalidArgument("support depth: region depth " + std::to_string(zh) + " m, size " +
                          std::to_string(sz) + " m");
  double sum = 0.0;
  for (const float z : depths) sum += depthAffiliated(z, zh, sz) ? double(z) : zh;
  return sum / double(depths.size());
}

// eq. (11)
AdaptiveSupport adaptiveSupport(double zs, double sigmaPx, double deltaM, double tau,
                                const AdaptiveSupportParameters& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(zs) || !positive(sigmaPx) || !positive(deltaM) || !positive(tau) ||
      !positive(p.sigma0) || !positive(p.tau0))
    throw InvalidArgument("adaptive support: z_s " + std::to_string(zs) + ", sigma " +
                          std::to_string(sigmaPx) + ", delta " + std::to_string(deltaM) + ", tau " +
                          std::to_string(tau) + " must all be positive");
  if (!(p.fixedSupportDepthM >= 0.0) || !std::isfinite(p.fixedSupportDepthM))
    throw InvalidArgument("adaptive support: fixedSupportDepthM must be >= 0");
  const double z = p.fixedSupportDepthM > 0.0 ? p.fixedSupportDepthM : zs;
  return {p.sigma0 * sigmaPx / z, p.sigma0 * deltaM / z, int(std::lround(p.tau0 * tau))};
}

}  // namespace adhuc::description
