#pragma once
// Laptev's space-time interest points, the Harris3D detector of Table I's
// Color-Harris3D and Depth-Harris3D (I. Laptev, "On space-time interest
// points", IJCV 64(2/3), 2005; I. Laptev, T. Lindeberg, ICCV 2003):
//
//   L    = g(sigma_l^2, tau_l^2) * f                 (space-time Gaussian)
//   mu   = g(s sigma_l^2, s tau_l^2) * (grad L grad L^T),  grad = (Lx, Ly, Lt)
//   H    = det(mu) - k trace^3(mu)
//
// and an interest point wherever H has a space-time local maximum (its 26
// neighbours in x, y, t) above a threshold. Over whole frames: a detector
// that does not know where people are, as the paper's baselines are. One
// scale, sigma_l^2 = 4, tau_l^2 = 2: the first of the grid Laptev's MATLAB
// detection scripts search (sigma^2 in {4, 8}, tau^2 in {2, 4}, integration
// at 2x); the multi-scale search and scale selection are left out
// (docs/recognition.md).
//
// A host (CPU) stage, not a device kernel: it is a baseline measured against
// AdHuC, not part of the engine's path.
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/harris3d_parameters.hpp"
#include "adhuc/image.hpp"

namespace adhuc::features {

// Interest points of frame t - latencyFrames() (person = -1, response = H in
// units of 1e-12; depth and support not set).
class Harris3dDetector {
 public:
  explicit Harris3dDetector(Harris3dParameters parameters = {});
  const Harris3dParameters& parameters() const noexcept { return p_; }
  int latencyFrames() const noexcept { return latency_; }
  // Frames in order; a gap (or another size) restarts the warm-up. Throws
  // InvalidArgument for a depth-only frame when it reads luma.
  std::vector<Feature> process(const saliency::ChannelFrame& frame);

 private:
  struct Products {  // Lx^2, Ly^2, Lt^2, LxLy, LxLt, LyLt
    Image<float> v[6];
  };
  Harris3dParameters p_;
  std::vector<float> localSpace_, localTime_, integSpace_, integTime_;  // taps from -r to r
  int latency_ = 0;
  std::int64_t next_ = 0;  // the frame index expected next
  int width_ = 0, height_ = 0;
  std::deque<Image<float>> smoothed_;  // f blurred in space, last 2 rt + 1 frames
  std::deque<Image<float>> local_;     // L, last 3 frames
  std::deque<Products> products_;      // blurred in space, last 2 ri + 1 frames
  std::deque<Image<float>> harris_;    // H, last 3 frames
};

// Harris3D as a recognition representation: the detector above, each point
// described by HOG3D (standing in for Laptev's HOG/HOF, as for the cuboids)
// over Laptev et al. 2008's volume, 18 sigma_l pixels by 8 tau_l frames,
// and given to the person whose affiliation-region box holds it (the
// nearest in depth where boxes overlap); points in no box are dropped.
class Harris3dFeatures {
 public:
  struct Parameters {
    Harris3dParameters detection;
    double sideSigmas = kHarris3dSideSigmas;
    double framesTaus = kHarris3dFramesTaus;
    bool describe = true;
  };
  explicit Harris3dFeatures(Parameters parameters);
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
  // The affiliation regions of the frame the last process() returned
  // features of (its people); empty before any frame.
  std::span<const tracking::AffiliationRegion> regionsOfFeatureFrame() const noexcept {
    const auto* people = regions_.at(featureFrame_);
    if (!people) return {};
    return *people;
  }

 private:
  Parameters parameters_;
  Harris3dDetector detector_;
  int side_ = 0, frames_ = 0, latency_ = 0;
  saliency::FrameHistory history_;
  DelayedRegions regions_;
  std::int64_t featureFrame_ = -1;  // t of the last process()
  std::int64_t unaffiliated_ = 0;
};

}  // namespace adhuc::features
