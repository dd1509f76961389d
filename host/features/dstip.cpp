#include "adhuc/features/dstip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adhuc/error.hpp"
#include "adhuc/kernel_abi.h"
#include "whole_frame.hpp"

namespace adhuc::features {

DstipFeatures::DstipFeatures(Parameters p)
    : parameters_(p),
      spatial_(saliency::GaussianTaps::make(p.detection.sigmaPx)),
      temporal_(saliency::GaborTaps::make(p.detection.tau, p.detection.omegaTau)),
      history_(1) {
  parameters_.detection.alpha = 1.0;
  const auto& d = parameters_.detection;
  responseThreshold(d.threshold);
  supportFrames_ =
      description::adaptiveSupport(1.0, d.sigmaPx, d.deltaM, d.tau, p.support).tauFrames;
  if (supportFrames_ < ADHUC_HOG3D_CELLS_T || supportFrames_ > 255)
    throw InvalidArgument("dstip: tau_0 tau = " + std::to_string(supportFrames_) +
                          " frames; the descriptor needs 3 to 255");
  history_ = saliency::FrameHistory(historyFrames(temporal_.radius, supportFrames_, latency_));
}

std::vector<Feature> DstipFeatures::process(Backend& backend, const RgbdFrame& frame,
                                            std::span<const tracking::AffiliationRegion> regions,
                                            saliency::ChannelFrame c) {
  saliency::checkChannelsOf(c, frame);
  const std::int64_t previous = history_.empty() ? frame.index - 1 : history_.newest();
  // Noise suppression: a pixel without a reading keeps its last one, so
  // depth flipping between a reading and none is no change to filter.
  if (frame.index != previous + 1 || held_.width() != c.width() || held_.height() != c.height()) {
    held_ = c.depthCm;
    heldM_ = c.depthM;
  }
  for (std::size_t i = 0; i < c.depthCm.pixels().size(); ++i) {
    if (c.depthCm.data()[i] == 0 && held_.data()[i] != 0) {
      c.depthCm.data()[i] = held_.data()[i];
      c.depthM.data()[i] = heldM_.data()[i];
      ++corrected_;
    }
    held_.data()[i] = c.depthCm.data()[i];
    heldM_.data()[i] = c.depthM.data()[i];
  }
  history_.push(std::move(c));
  regions_.push(frame.index, regions, latency_);
  const std::int64_t t = frame.index - latency_;
  const int rt = temporal_.radius, half = supportFrames_ / 2;
  const auto* people = regions_.at(t);
  if (!history_.holds(std::min(t - rt, t - half - 1), frame.index) || !people) return {};
  const auto& d = parameters_.detection;

  std::vector<Feature> features;
  for (auto& f : wholeFrameMaxima(backend, history_, t, d, spatial_, temporal_)) {
    const tracking::AffiliationRegion* owner = ownerByBox(*people, f);
    if (!owner) {
      ++unaffiliated_;
      continue;
    }
    // Detect, then assign: the nearest valid depth at the point over the
    // last tau frames.
    double zs = std::numeric_limits<double>::infinity();
    for (int j = 0; j < std::max(1, int(std::lround(d.tau))); ++j) {
      const float z = history_.at(t - j).depthM.at(f.x, f.y);
      if (z >= kMinValidDepthM && z <= kMaxValidDepthM) zs = std::min(zs, double(z));
    }
    if (!std::isfinite(zs)) continue;  // no valid reading at the point yet
    f.person = owner->id;
    f.supportDepthM = zs;
    f.support = description::adaptiveSupport(zs, d.sigmaPx, d.deltaM, d.tau, parameters_.support);
    const int side =
        std::clamp(int(std::lround(f.support.sigmaPx)), ADHUC_HOG3D_CELLS_X, ADHUC_HOG3D_MAX_SIDE);
    f.region = {t - half, supportFrames_, f.x - side / 2, f.y - side / 2, side, wholeSensorRange()};
    features.push_back(std::move(f));
  }
  if (parameters_.describe) describeAll(backend, history_, features);
  return features;
}

}  // namespace adhuc::features
