#pragma once
// The adaptive support of a feature, METHOD.md eq. (7), (8) and (11).
#include <cstdint>
#include <span>

namespace adhuc::description {

// eq. (7) depth affiliation indicator h(z) = 1(z >= z_h - s_z/2) 1(z <= z_h + s_z/2).
// An invalid reading (0, NaN, inf) is outside every region.
bool depthAffiliated(float zM, double regionDepthM, double regionDepthSizeM) noexcept;

// eq. (8) support depth: the mean over the tau frames t, t-1, ..., t-tau+1 of
// the feature pixel's depth where it is affiliated, z_h where it is not.
// Proposition 1: the result lies in [z_h - s_z/2, z_h + s_z/2].
// `depthsNewestFirst` holds z(x, y, t - j) for j = 0..tau-1 (tau >= 1).
double supportDepth(std::span<const float> depthsNewestFirst, double regionDepthM,
                    double regionDepthSizeM);

// eq. (11): the support region's sizes for a feature detected at scales
// (sigma, delta, tau) whose support depth is z_s.
struct AdaptiveSupport {
  double sigmaPx = 0;  // sigma_s = sigma_0 sigma / z_s: the support's side in pixels
  double deltaM = 0;   // delta_s = sigma_0 delta / z_s: its depth half-extent
  int tauFrames = 0;   // tau_s = tau_0 tau: its length in frames (not adapted)
};

struct AdaptiveSupportParameters {
  double sigma0 = 8.0;  // paper sec. IV
  double tau0 = 5.0;    // paper sec. IV
  // 0: adaptive, eq. (11) at each feature's z_s (the paper). > 0: every
  // support sized as if at this depth: the fixed-size ablation the adaptive
  // descriptor is measured against (docs/features.md).
  double fixedSupportDepthM = 0.0;
};

// Throws InvalidArgument unless z_s and the scales are positive and finite.
AdaptiveSupport adaptiveSupport(double supportDepthM, double sigmaPx, double deltaM, double tau,
                                const AdaptiveSupportParameters& p = {});

}  // namespace adhuc::description
