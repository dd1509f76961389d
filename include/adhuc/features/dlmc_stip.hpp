#pragma once
// Ni, Wang and Moulin's depth-layered multi-channel STIPs, Table I's
// DLMC-STIP (B. Ni, G. Wang, P. Moulin, "RGBD-HuDaAct: a color-depth video
// database for human daily activity recognition", ICCV Workshops 2011):
// Laptev's space-time interest points on the color video, each put into one
// of M depth layers by the depth at the point, and one bag of words per layer
// (M channels), concatenated. METHOD.md: "STIPs detected per depth layer (8
// layers)".
//
// Here: the Color-Harris3D stage as it is (Harris3dFeatures on luma, HOG3D
// standing in for HOG/HOF as for every baseline, box affiliation), then the
// layer of each point as its channel (Feature::channel); recognition's
// histograms have words x layers bins (features::histogramChannels). The
// layers split the sensor's valid range, 0.5 to 8 m (the range every
// whole-frame detector here uses), into equal slabs; a point without a depth
// reading takes its person's depth (the affiliation region's centre). Both
// choices are this engine's, the paper leaves them open (docs/recognition.md).
#include <span>
#include <vector>

#include "adhuc/features/harris3d.hpp"

namespace adhuc::features {

class DlmcStipFeatures {
 public:
  struct Parameters {
    Harris3dFeatures::Parameters harris;  // detection.depth is forced false: color STIPs
    int layers = 8;                       // M, the paper (Fig. 5(f), "eight layers in total")
    double nearM = 0.5;                   // the layers' extent: the sensor's valid range
    double farM = 8.0;
  };
  explicit DlmcStipFeatures(Parameters parameters);
  const Parameters& parameters() const noexcept { return parameters_; }
  int latencyFrames() const noexcept { return harris_.latencyFrames(); }
  // The layer of a depth: floor(M (z - near) / (far - near)), clamped to
  // [0, M - 1]; -1 for no reading (0, NaN, inf).
  int layerOf(double zM) const noexcept;
  // As HumanCenteredFeatures::process; each feature's channel is its layer.
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions) {
    return process(backend, frame, regions, saliency::makeChannelFrame(frame));
  }
  // The same with the frame's channels made beforehand (channels =
  // saliency::makeChannelFrame(frame); Pipeline makes them in its front half).
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions,
                               saliency::ChannelFrame channels);

 private:
  Parameters parameters_;
  Harris3dFeatures harris_;
};

}  // namespace adhuc::features
