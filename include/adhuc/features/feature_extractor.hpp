#pragma once
// Human-centred multi-channel features, METHOD.md sec. 3-4, as the pipeline
// runs them: per frame, for every affiliation region A_h, the saliency
// response (eq. 1-6), its local maxima on the person's surface, each
// feature's support depth and adaptive support (eq. 7-11) and its HOG3D
// descriptor (eq. 12). Nothing outside A_h is filtered.
//
// The temporal filter looks `radius` frames ahead, so the features of frame
// t come out `latencyFrames()` frames later, with the region A_h(t) the
// tracker gave for frame t. Decisions the paper leaves open (which depth the
// pass-through is centred on, alpha, the threshold, the suppression radius,
// the support's pixel geometry) are in docs/features.md.
#include <cstdint>
#include <deque>
#include <map>
#include <span>
#include <vector>

#include "adhuc/description/hog3d.hpp"
#include "adhuc/description/support_depth.hpp"
#include "adhuc/features/harris3d_parameters.hpp"
#include "adhuc/frame.hpp"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/saliency/saliency_response.hpp"
#include "adhuc/saliency/spatial_filter.hpp"
#include "adhuc/tracking/tracker.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::features {

struct Feature {
  int person = 0;                        // h: the identity of the region it was found in
  std::int64_t frame = 0;                // t
  int x = 0, y = 0;                      // pixel
  float zM = 0;                          // z(x, y, t)
  std::int64_t response = 0;             // R at the feature (kernel_abi.h units)
  double supportDepthM = 0;              // z_s, eq. (8)
  description::AdaptiveSupport support;  // eq. (11)
  description::SupportRegion region;     // the pixels and frames described
  std::vector<float> descriptor;         // eq. (12), kDescriptorLength; empty if not described
  // The bag-of-words histogram it counts in: DLMC-STIP's depth layer, 0 for
  // every single-channel representation (features::histogramChannels).
  int channel = 0;
};

struct DetectionParameters {
  double sigmaPx = 5.0;   // sigma, paper sec. IV
  double deltaM = 0.25;   // delta, paper sec. IV: pass-through half-width
  double tau = 3.0;       // tau (frames), paper sec. IV
  double omegaTau = 0.6;  // omega = 0.6 / tau, eq. (5)
  // alpha of eq. (6), not given by the paper: 0.5 weighs intensity and depth
  // alike (their samples share a scale, kernel_abi.h). Depth-only input
  // always uses 1.
  double alpha = 0.5;
  // R must exceed this, in units of (sample / 255)^2, samples being luma or
  // depth in cm; Dollar et al.'s cuboid detector uses 2e-4 on [0, 1] images.
  // docs/features.md has the measurement behind the value.
  double threshold = 2e-4;
  int suppressionRadiusPx = 5;  // local maxima within (2 r + 1)^2 pixels: r = sigma
};

// R in kernel_abi.h units for a threshold in (sample / 255)^2.
std::int64_t responseThreshold(double normalized);

class HumanCenteredFeatures {
 public:
  struct Parameters {
    DetectionParameters detection;
    description::AdaptiveSupportParameters support;  // sigma_0 = 8, tau_0 = 5
    bool describe = true;                            // false: detection only (no HOG3D)
    // Used by the whole-frame cuboid representations only (depth-cuboid,
    // color-cuboid, 4d-lst: WholeFrameCuboidFeatures): their fixed support's
    // side in detection sigmas (Dollar et al. 2005: 6, i.e. 30 px). Here so
    // that a model remembers it; AdHuC's own support follows eq. (11).
    double cuboidSideSigmas = 6.0;
    // Used by the Harris3D representations only (depth-harris3d,
    // color-harris3d, dlmc-stip: Harris3dFeatures): the detector's scales,
    // k and threshold (`depth` is the representation's) and the described
    // volume in sigma_l and tau_l. Here so that a model remembers what its
    // words were learnt from.
    Harris3dParameters harris3d;
    double harris3dSideSigmas = kHarris3dSideSigmas;
    double harris3dFramesTaus = kHarris3dFramesTaus;
  };

  HumanCenteredFeatures();
  explicit HumanCenteredFeatures(Parameters parameters);
  const Parameters& parameters() const noexcept { return parameters_; }

  // How many frames after a frame its features come out.
  int latencyFrames() const noexcept { return latency_; }

  // Takes frame t and its affiliation regions; returns the features of frame
  // t - latencyFrames() (none until enough frames have been seen, and none
  // for a person not seen in that frame). Frames must come in order; a gap
  // restarts the warm-up.
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions) {
    return process(backend, frame, regions, saliency::makeChannelFrame(frame));
  }
  // The same with the frame's channels made beforehand (channels =
  // saliency::makeChannelFrame(frame); Pipeline makes them in its front half).
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions,
                               saliency::ChannelFrame channels);

  // The frames the filters read, for other detectors sharing them.
  const saliency::FrameHistory& history() const noexcept { return history_; }

 private:
  struct RegionRecord {
    std::int64_t frame;
    Rect box;
    double depthM, depthSizeM;
  };
  // The record of `person` nearest in time to `frame`.
  const RegionRecord& nearest(const std::deque<RegionRecord>& records, std::int64_t frame) const;

  Parameters parameters_;
  saliency::GaussianTaps spatial_;
  saliency::GaborTaps temporal_;
  int supportFrames_ = 0;
  int latency_ = 0;
  saliency::FrameHistory history_;
  std::map<int, std::deque<RegionRecord>> people_;
};

// The comparison the issue asks for: Dollar et al.'s cuboid detector over the
// whole frame (the same response and maxima, with no affiliation region and
// a pass-through covering the sensor's whole range), i.e. what a detector
// that does not know where people are finds. Detection only.
class WholeFrameCuboidDetector {
 public:
  explicit WholeFrameCuboidDetector(DetectionParameters parameters = {});
  int latencyFrames() const noexcept { return temporal_.radius; }
  // Features of frame t - latencyFrames(), person = -1.
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame);

 private:
  DetectionParameters parameters_;
  saliency::GaussianTaps spatial_;
  saliency::GaborTaps temporal_;
  saliency::FrameHistory history_;
};

// Dollar et al.'s cuboids as a recognition representation: the baseline that
// AdHuC's human-centred, adaptive features are measured against (Table I's
// Depth-Cuboid and Color-Cuboid). The whole-frame detector above; each
// feature described over a fixed cuboid, Dollar's size (side 6 sigma pixels,
// 6 tau frames) whatever its depth, with no depth masking; then given to the
// person whose affiliation-region box holds it (the nearest in depth where
// boxes overlap) - the paper's baselines get a people localizer "so that they
// can do ARMI at all". Features in no box belong to nobody and are dropped
// (counted). HOG3D stands in for Dollar's PCA-reduced gradient descriptor so
// that the comparison isolates detection and affiliation (docs/recognition.md).
// The affiliation regions of the frames whose features a whole-frame stage
// has still to give out: the features of frame t come out at t + latency and
// belong to the people of frame t.
class DelayedRegions {
 public:
  // Frames in order, keeping the last latency + 1; a gap forgets those before it.
  void push(std::int64_t frame, std::span<const tracking::AffiliationRegion> regions, int latency);
  // The regions of frame t; nullptr where it was not held (warm-up, gap).
  const std::vector<tracking::AffiliationRegion>* at(std::int64_t t) const noexcept;

 private:
  std::deque<std::pair<std::int64_t, std::vector<tracking::AffiliationRegion>>> held_;
};

class WholeFrameCuboidFeatures {
 public:
  struct Parameters {
    DetectionParameters detection;  // alpha 1: Depth-Cuboid, 0: Color-Cuboid
    double sideSigmas = 6.0;        // Dollar et al. 2005: side ~ 6 sigma
    double framesTaus = 6.0;        // and ~ 6 tau frames
    bool describe = true;
  };
  explicit WholeFrameCuboidFeatures(Parameters parameters);
  const Parameters& parameters() const noexcept { return parameters_; }
  int latencyFrames() const noexcept { return latency_; }
  // As HumanCenteredFeatures::process.
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions) {
    return process(backend, frame, regions, saliency::makeChannelFrame(frame));
  }
  // The same with the frame's channels made beforehand (channels =
  // saliency::makeChannelFrame(frame); Pipeline makes them in its front half).
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions,
                               saliency::ChannelFrame channels);
  // Features found in no person's box so far.
  std::int64_t unaffiliated() const noexcept { return unaffiliated_; }

 private:
  Parameters parameters_;
  saliency::GaussianTaps spatial_;
  saliency::GaborTaps temporal_;
  int side_ = 0, frames_ = 0, latency_ = 0;
  saliency::FrameHistory history_;
  DelayedRegions regions_;
  std::int64_t unaffiliated_ = 0;
};

}  // namespace adhuc::features
