#include "adhuc/features/feature_extractor.hpp"

#include <algorithm>
#include <cmath>

#include "adhuc/backend.hpp"
#include "adhuc/kernel_abi.h"
#include "whole_frame.hpp"

namespace adhuc::features {

namespace {

int alphaQ8(double alpha, bool hasColor) {
  if (!hasColor) return ADHUC_ALPHA_ONE;  // sec. 3: depth-only input
  if (!(alpha >= 0.0 && alpha <= 1.0))
    throw InvalidArgument("features: alpha must be in [0, 1], got " + std::to_string(alpha));
  return int(std::lround(alpha * ADHUC_ALPHA_ONE));
}

// Local maxima flags -> features, in row-major order (the same on every backend).
std::vector<Feature> collect(const Image<std::uint8_t>& flags, const Image<std::int64_t>& response,
                             const Image<float>& depth, Rect region, int person,
                             std::int64_t frame) {
  std::vector<Feature> out;
  for (int y = 0; y < flags.height(); ++y)
    for (int x = 0; x < flags.width(); ++x)
      if (flags.at(x, y)) {
        Feature f;
        f.person = person;
        f.frame = frame;
        f.x = region.x + x;
        f.y = region.y + y;
        f.zM = depth.at(f.x, f.y);
        f.response = response.at(x, y);
        out.push_back(std::move(f));
      }
  return out;
}

}  // namespace

int historyFrames(int filterRadius, int supportFrames, int& latency) {
  const int before = std::max(filterRadius, supportFrames / 2 + 1);
  const int after = std::max(filterRadius, supportFrames - supportFrames / 2);
  latency = after;
  return before + after + 1;
}

std::int64_t responseThreshold(double normalized) {
  if (!(normalized >= 0.0) || !std::isfinite(normalized))
    throw InvalidArgument("features: threshold must be >= 0, got " + std::to_string(normalized));
  // R = 256 (Q12 response)^2: (sample / 255)^2 -> 256 * 4096^2 * 255^2.
  const double scale = double(ADHUC_ALPHA_ONE) * 4096.0 * 4096.0 * 255.0 * 255.0;
  return std::int64_t(std::llround(normalized * scale));
}

HumanCenteredFeatures::HumanCenteredFeatures() : HumanCenteredFeatures(Parameters{}) {}

HumanCenteredFeatures::HumanCenteredFeatures(Parameters p)
    : parameters_(p),
      spatial_(saliency::GaussianTaps::make(p.detection.sigmaPx)),
      temporal_(saliency::GaborTaps::make(p.detection.tau, p.detection.omegaTau)),
      history_(1) {
  const auto& d = p.detection;
  if (!(d.deltaM > 0.0) || !std::isfinite(d.deltaM))
    throw InvalidArgument("features: delta must be positive, got " + std::to_string(d.deltaM));
  if (d.suppressionRadiusPx < 0 || d.suppressionRadiusPx > ADHUC_MAX_SUPPRESSION_RADIUS)
    throw InvalidArgument("features: suppression radius " + std::to_string(d.suppressionRadiusPx) +
                          " outside [0, " + std::to_string(ADHUC_MAX_SUPPRESSION_RADIUS) + "]");
  alphaQ8(d.alpha, true);
  responseThreshold(d.threshold);
  // eq. (11): tau_s = tau_0 tau frames, centred on the feature's frame.
  supportFrames_ =
      description::adaptiveSupport(1.0, d.sigmaPx, d.deltaM, d.tau, p.support).tauFrames;
  if (supportFrames_ < ADHUC_HOG3D_CELLS_T || supportFrames_ > 255)
    throw InvalidArgument("features: tau_0 tau = " + std::to_string(supportFrames_) +
                          " frames; the descriptor needs 3 to 255");
  history_ = saliency::FrameHistory(historyFrames(temporal_.radius, supportFrames_, latency_));
}

const HumanCenteredFeatures::RegionRecord& HumanCenteredFeatures::nearest(
    const std::deque<RegionRecord>& records, std::int64_t frame) const {
  const RegionRecord* best = &records.front();
  for (const auto& r : records)
    if (std::llabs(r.frame - frame) < std::llabs(best->frame - frame)) best = &r;
  return *best;
}

std::vector<Feature> HumanCenteredFeatures::process(
    Backend& backend, const RgbdFrame& frame, std::span<const tracking::AffiliationRegion> regions,
    saliency::ChannelFrame channels) {
  saliency::checkChannelsOf(channels, frame);
  const std::int64_t previous = history_.empty() ? frame.index - 1 : history_.newest();
  history_.push(std::move(channels));
  if (frame.index != previous + 1) people_.clear();  // the history restarted
  for (const auto& a : regions) {
    if (a.box.empty() || !(a.center[2] > 0.0f) || !std::isfinite(a.center[2])) continue;
    Rect box = a.box;  // clip to the frame
    const int x1 = std::min(box.x + box.width, frame.depthM.width());
    const int y1 = std::min(box.y + box.height, frame.depthM.height());
    box.x = std::max(box.x, 0);
    box.y = std::max(box.y, 0);
    box.width = x1 - box.x;
    box.height = y1 - box.y;
    if (box.empty()) continue;
    people_[a.id].push_back({frame.index, box, double(a.center[2]), double(a.size[2])});
  }
  // Forget what no filter will read again.
  const std::int64_t keepFrom = frame.index - history_.capacity();
  for (auto it = people_.begin(); it != people_.end();) {
    auto& q = it->second;
    while (!q.empty() && q.front().frame < keepFrom) q.pop_front();
    it = q.empty() ? people_.erase(it) : std::next(it);
  }

  const std::int64_t t = frame.index - latency_;
  const int rt = temporal_.radius;
  const int half = supportFrames_ / 2;
  if (!history_.holds(std::min(t - rt, t - half - 1), frame.index)) return {};
  const auto& d = parameters_.detection;
  const int alpha = alphaQ8(d.alpha, history_.hasColor());
  const std::int64_t threshold = responseThreshold(d.threshold);
  const saliency::ChannelFrame& at = history_.at(t);

  std::vector<Feature> features;
  for (const auto& [person, records] : people_) {
    const auto now = std::find_if(records.begin(), records.end(),
                                  [&](const RegionRecord& r) { return r.frame == t; });
    if (now == records.end()) continue;
    // The pass-through of each frame the temporal filter reads is centred on
    // that frame's z_h (the nearest known one before the person was found).
    std::vector<saliency::PassThroughWindow> windows;
    for (int i = -rt; i <= rt; ++i)
      windows.push_back(
          saliency::PassThroughWindow::around(nearest(records, t + i).depthM, d.deltaM));
    const saliency::ResponseInput input{history_, t, now->box, windows, temporal_, spatial_, alpha};
    // The person's surface: depths inside A_h's depth extent (eq. 7's h(z)).
    const float nearM = float(now->depthM - now->depthSizeM / 2.0);
    const float farM = std::nextafter(float(now->depthM + now->depthSizeM / 2.0), 1e9f);
    const saliency::PassThroughWindow surface{std::max(nearM, float(kMinValidDepthM)), farM};
    if (!(surface.nearM < surface.farM)) continue;
    const auto r = backend.responseAndMaxima(input, surface, threshold, d.suppressionRadiusPx);
    auto found = collect(r.maxima, r.response, at.depthM, now->box, person, t);
    for (auto& f : found) {
      // eq. (8) over frames t, t-1, ..., t-tau+1 at the feature's pixel.
      std::vector<float> depths;
      for (int j = 0; j < int(std::lround(d.tau)); ++j)
        depths.push_back(history_.at(t - j).depthM.at(f.x, f.y));
      f.supportDepthM = description::supportDepth(depths, now->depthM, now->depthSizeM);
      f.support = description::adaptiveSupport(f.supportDepthM, d.sigmaPx, d.deltaM, d.tau,
                                               parameters_.support);
      const int side = std::clamp(int(std::lround(f.support.sigmaPx)), ADHUC_HOG3D_CELLS_X,
                                  ADHUC_HOG3D_MAX_SIDE);
      f.region = {
          t - half,       supportFrames_,
          f.x - side / 2, f.y - side / 2,
          side,           saliency::PassThroughWindow::around(f.supportDepthM, f.support.deltaM)};
      features.push_back(std::move(f));
    }
  }
  if (parameters_.describe) describeAll(backend, history_, features);
  return features;
}

WholeFrameCuboidDetector::WholeFrameCuboidDetector(DetectionParameters p)
    : parameters_(p),
      spatial_(saliency::GaussianTaps::make(p.sigmaPx)),
      temporal_(saliency::GaborTaps::make(p.tau, p.omegaTau)),
      history_(2 * temporal_.radius + 1) {}

std::vector<Feature> wholeFrameMaxima(Backend& backend, const saliency::FrameHistory& history,
                                      std::int64_t t, const DetectionParameters& p,
                                      const saliency::GaussianTaps& spatial,
                                      const saliency::GaborTaps& temporal,
                                      const std::function<void(Image<std::int64_t>&)>& filter) {
  const int rt = temporal.radius;
  const saliency::ChannelFrame& at = history.at(t);
  const saliency::PassThroughWindow all = wholeSensorRange();
  const Rect whole{0, 0, at.depthM.width(), at.depthM.height()};
  const saliency::ResponseInput input{history,
                                      t,
                                      whole,
                                      std::vector(std::size_t(2 * rt + 1), all),
                                      temporal,
                                      spatial,
                                      alphaQ8(p.alpha, history.hasColor())};
  Image<std::int64_t> response = backend.saliencyResponse(input);
  if (filter) filter(response);
  const saliency::LocalMaximaInput maxima{
      response, at.depthM, whole, all, responseThreshold(p.threshold), p.suppressionRadiusPx};
  return collect(backend.localMaxima(maxima), response, at.depthM, whole, -1, t);
}

std::vector<Feature> WholeFrameCuboidDetector::process(Backend& backend, const RgbdFrame& frame) {
  history_.push(saliency::makeChannelFrame(frame));
  const int rt = temporal_.radius;
  const std::int64_t t = frame.index - rt;
  if (!history_.holds(t - rt, frame.index)) return {};
  return wholeFrameMaxima(backend, history_, t, parameters_, spatial_, temporal_);
}

WholeFrameCuboidFeatures::WholeFrameCuboidFeatures(Parameters p)
    : parameters_(p),
      spatial_(saliency::GaussianTaps::make(p.detection.sigmaPx)),
      temporal_(saliency::GaborTaps::make(p.detection.tau, p.detection.omegaTau)),
      history_(1) {
  const auto& d = p.detection;
  if (!(p.sideSigmas > 0) || !(p.framesTaus > 0) || !std::isfinite(p.sideSigmas) ||
      !std::isfinite(p.framesTaus))
    throw InvalidArgument("cuboid features: the cuboid's size must be positive");
  side_ = int(std::lround(p.sideSigmas * d.sigmaPx));
  frames_ = int(std::lround(p.framesTaus * d.tau));
  if (side_ < ADHUC_HOG3D_CELLS_X || side_ > ADHUC_HOG3D_MAX_SIDE ||
      frames_ < ADHUC_HOG3D_CELLS_T || frames_ > 255)
    throw InvalidArgument("cuboid features: a cuboid of " + std::to_string(side_) + " pixels by " +
                          std::to_string(frames_) + " frames is outside what HOG3D describes");
  alphaQ8(d.alpha, true);
  responseThreshold(d.threshold);
  history_ = saliency::FrameHistory(historyFrames(temporal_.radius, frames_, latency_));
}

std::vector<Feature> WholeFrameCuboidFeatures::process(
    Backend& backend, const RgbdFrame& frame, std::span<const tracking::AffiliationRegion> regions,
    saliency::ChannelFrame channels) {
  saliency::checkChannelsOf(channels, frame);
  history_.push(std::move(channels));
  regions_.push(frame.index, regions, latency_);
  const std::int64_t t = frame.index - latency_;
  const int half = frames_ / 2;
  const auto* people = regions_.at(t);
  if (!history_.holds(std::min(t - temporal_.radius, t - half - 1), frame.index) || !people)
    return {};
  std::vector<Feature> features = affiliateFixedSupports(
      wholeFrameMaxima(backend, history_, t, parameters_.detection, spatial_, temporal_), *people,
      t, side_, frames_, unaffiliated_);
  if (parameters_.describe) describeAll(backend, history_, features);
  return features;
}

}  // namespace adhuc::features
