#include "whole_frame.hpp"

#include <cmath>

#include "adhuc/backend.hpp"
#include "adhuc/kernel_abi.h"

namespace adhuc::features {

const tracking::AffiliationRegion* ownerByBox(std::span<const tracking::AffiliationRegion> people,
                                              const Feature& f) {
  const tracking::AffiliationRegion* owner = nullptr;
  for (const auto& a : people)
    if (a.box.contains(f.x, f.y) &&
        (!owner || std::abs(a.center[2] - f.zM) < std::abs(owner->center[2] - f.zM)))
      owner = &a;
  return owner;
}

void DelayedRegions::push(std::int64_t frame, std::span<const tracking::AffiliationRegion> regions,
                          int latency) {
  if (!held_.empty() && frame != held_.back().first + 1) held_.clear();
  held_.emplace_back(frame, std::vector(regions.begin(), regions.end()));
  while (held_.front().first < frame - latency) held_.pop_front();
}

const std::vector<tracking::AffiliationRegion>* DelayedRegions::at(std::int64_t t) const noexcept {
  for (const auto& [frame, regions] : held_)
    if (frame == t) return &regions;
  return nullptr;
}

std::vector<Feature> affiliateFixedSupports(std::vector<Feature> found,
                                            std::span<const tracking::AffiliationRegion> people,
                                            std::int64_t t, int side, int frames,
                                            std::int64_t& unaffiliated) {
  std::vector<Feature> out;
  for (auto& f : found) {
    const tracking::AffiliationRegion* owner = ownerByBox(people, f);
    if (!owner) {
      ++unaffiliated;
      continue;
    }
    f.person = owner->id;
    f.supportDepthM = f.zM;  // not used: the support's size does not depend on depth
    f.support = {double(side), 0.0, frames};
    f.region = {t - frames / 2, frames, f.x - side / 2, f.y - side / 2, side, wholeSensorRange()};
    out.push_back(std::move(f));
  }
  return out;
}

void describeAll(Backend& backend, const saliency::FrameHistory& history,
                 std::vector<Feature>& features) {
  if (features.empty()) return;
  std::vector<description::SupportRegion> supports;
  for (const auto& f : features) supports.push_back(f.region);
  const Image<std::int64_t> bins = backend.hog3dBinning({history, supports});
  for (std::size_t i = 0; i < features.size(); ++i)
    features[i].descriptor = description::normalizeDescriptor(
        {&bins.at(0, int(i)), std::size_t(ADHUC_HOG3D_ROW_VALUES)});
}

}  // namespace adhuc::features
