#pragma once
// What the whole-frame representations (the cuboids, Harris3D) share: the
// sensor's valid range as their "pass-through", the rule giving a feature to
// a person, and HOG3D over all of a frame's features at once.
#include <functional>
#include <span>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"

namespace adhuc::features {

inline constexpr double kMinValidDepthM = 0.5;  // paper sec. IV: Kinect's valid range
inline constexpr double kMaxValidDepthM = 8.0;

inline saliency::PassThroughWindow wholeSensorRange() {
  return {float(kMinValidDepthM), float(kMaxValidDepthM)};
}

// The person whose affiliation-region box holds the feature's pixel, the
// nearest in depth (to f.zM) where boxes overlap; nullptr for nobody. The
// paper's baselines get a people localizer "so that they can do ARMI at all".
const tracking::AffiliationRegion* ownerByBox(std::span<const tracking::AffiliationRegion> people,
                                              const Feature& f);

// The cuboid response over the whole frame t (the history holds t +- the
// temporal radius) with a pass-through spanning the sensor's range, `filter`
// (if set) applied to it, and its local maxima: features with person = -1.
// (host/features/feature_extractor.cpp)
std::vector<Feature> wholeFrameMaxima(Backend& backend, const saliency::FrameHistory& history,
                                      std::int64_t t, const DetectionParameters& p,
                                      const saliency::GaussianTaps& spatial,
                                      const saliency::GaborTaps& temporal,
                                      const std::function<void(Image<std::int64_t>&)>& filter = {});

// The frames a stage must keep: the temporal filter's radius either side of
// the feature's frame t, and the support's frames (centred on t, one more each
// side for the gradients). Sets the latency (frames after t) and returns the
// history's capacity. (host/features/feature_extractor.cpp)
int historyFrames(int filterRadius, int supportFrames, int& latency);

// The features of frame t given to their box owners (ownerByBox), each with
// a fixed support of `side` pixels by `frames` frames centred on it,
// unmasked; those in nobody's box are dropped and counted in `unaffiliated`.
// The cuboids' and Harris3D's rule (their supports do not depend on depth).
std::vector<Feature> affiliateFixedSupports(std::vector<Feature> found,
                                            std::span<const tracking::AffiliationRegion> people,
                                            std::int64_t t, int side, int frames,
                                            std::int64_t& unaffiliated);

// HOG3D over every feature's support region in one backend call, then eq. (12).
void describeAll(Backend& backend, const saliency::FrameHistory& history,
                 std::vector<Feature>& features);

}  // namespace adhuc::features
