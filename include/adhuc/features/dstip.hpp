#pragma once
// DSTIP, Table I's depth STIPs (L. Xia, J. K. Aggarwal, "Spatio-temporal
// depth cuboid similarity feature for activity recognition using depth
// camera", CVPR 2013), as this engine reads it (docs/recognition.md):
//  - detection: the cuboid response on depth over the whole frame, with
//    their noise suppression read as: a pixel without a depth reading keeps
//    its last reading before anything is filtered, so depth "flipping"
//    between a reading and none (the noise they name) is no change;
//  - support: detect, then assign: the support depth is the minimum valid
//    depth at the point over the last tau frames (METHOD.md), and the
//    support's size follows from it by eq. (11) (their "adaptable supporting
//    size"); unmasked, as their depth cuboid is;
//  - HOG3D in place of their DCSF descriptor, and the box affiliation rule of
//    the other whole-frame representations.
// The contrast with AdHuC: the support depth is taken after detection, at
// the point, not from the person the point belongs to (Proposition 1's
// "false descriptor size").
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"

namespace adhuc::features {

class DstipFeatures {
 public:
  struct Parameters {
    DetectionParameters detection;                   // alpha is 1: depth only
    description::AdaptiveSupportParameters support;  // sigma_0 = 8, tau_0 = 5
    bool describe = true;
  };
  explicit DstipFeatures(Parameters parameters);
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
  std::int64_t unaffiliated() const noexcept { return unaffiliated_; }
  std::int64_t corrected() const noexcept { return corrected_; }  // missing readings held

 private:
  Parameters parameters_;
  saliency::GaussianTaps spatial_;
  saliency::GaborTaps temporal_;
  int supportFrames_ = 0, latency_ = 0;
  saliency::FrameHistory history_;
  DelayedRegions regions_;
  Image<std::uint16_t> held_;  // each pixel's last reading (cm), 0 = none yet
  Image<float> heldM_;
  std::int64_t unaffiliated_ = 0, corrected_ = 0;
};

}  // namespace adhuc::features
