#include "adhuc/features/dlmc_stip.hpp"

#include <cmath>
#include <string>

#include "adhuc/error.hpp"

namespace adhuc::features {

namespace {

Harris3dFeatures::Parameters colorStips(Harris3dFeatures::Parameters p) {
  p.detection.depth = false;  // Ni et al. detect on the color video
  return p;
}

}  // namespace

DlmcStipFeatures::DlmcStipFeatures(Parameters p) : parameters_(p), harris_(colorStips(p.harris)) {
  parameters_.harris = colorStips(p.harris);
  if (p.layers < 1 || p.layers > 64)
    throw InvalidArgument("dlmc-stip: " + std::to_string(p.layers) +
                          " depth layers (1 to 64 are allowed)");
  if (!(p.nearM >= 0.0) || !(p.farM > p.nearM) || !std::isfinite(p.farM))
    throw InvalidArgument("dlmc-stip: the depth layers need 0 <= near < far (metres)");
}

int DlmcStipFeatures::layerOf(double zM) const noexcept {
  if (!(zM > 0.0) || !std::isfinite(zM)) return -1;
  const double u = double(parameters_.layers) * (zM - parameters_.nearM) /
                   (parameters_.farM - parameters_.nearM);
  if (!(u > 0.0)) return 0;
  return u >= double(parameters_.layers - 1) ? parameters_.layers - 1 : int(u);
}

std::vector<Feature> DlmcStipFeatures::process(Backend& backend, const RgbdFrame& frame,
                                               std::span<const tracking::AffiliationRegion> regions,
                                               saliency::ChannelFrame channels) {
  std::vector<Feature> features = harris_.process(backend, frame, regions, std::move(channels));
  const auto people = harris_.regionsOfFeatureFrame();
  for (auto& f : features) {
    int layer = layerOf(f.zM);
    if (layer < 0)
      for (const auto& a : people)
        if (a.id == f.person) layer = layerOf(a.center[2]);
    // A person always has a depth (its region's centre); 0 only if not.
    f.channel = layer < 0 ? 0 : layer;
  }
  return features;
}

}  // namespace adhuc::features
