#include "adhuc/features/representation.hpp"

#include "adhuc/error.hpp"

namespace adhuc::features {

namespace {

constexpr std::pair<Representation, const char*> kNames[] = {
    {Representation::AdHuC, "adhuc"},
    {Representation::DepthCuboid, "depth-cuboid"},
    {Representation::ColorCuboid, "color-cuboid"},
};

std::variant<HumanCenteredFeatures, WholeFrameCuboidFeatures> makeStage(
    Representation r, const HumanCenteredFeatures::Parameters& p) {
  if (r == Representation::AdHuC) return HumanCenteredFeatures(p);
  WholeFrameCuboidFeatures::Parameters c;
  c.detection = p.detection;
  c.detection.alpha = r == Representation::DepthCuboid ? 1.0 : 0.0;
  c.describe = p.describe;
  return WholeFrameCuboidFeatures(c);
}

}  // namespace

std::string representationName(Representation r) {
  for (const auto& [value, name] : kNames)
    if (value == r) return name;
  throw InvalidArgument("unknown representation " + std::to_string(int(r)));
}

Representation representationNamed(const std::string& name) {
  std::string known;
  for (const auto& [value, n] : kNames) {
    if (name == n) return value;
    known += std::string(known.empty() ? "" : ", ") + n;
  }
  throw InvalidArgument("unknown representation '" + name + "' (known: " + known + ")");
}

PersonFeatures::PersonFeatures(Representation r, const HumanCenteredFeatures::Parameters& p)
    : representation_(r), stage_(makeStage(r, p)) {}

int PersonFeatures::latencyFrames() const noexcept {
  return std::visit([](const auto& s) { return s.latencyFrames(); }, stage_);
}

std::vector<Feature> PersonFeatures::process(Backend& backend, const RgbdFrame& frame,
                                             std::span<const tracking::AffiliationRegion> regions) {
  // Depth-only input would silently turn intensity cuboids into depth ones.
  if (representation_ == Representation::ColorCuboid && !frame.hasColor())
    throw InvalidArgument("color-cuboid needs color frames; frame " + std::to_string(frame.index) +
                          " has depth only");
  return std::visit([&](auto& s) { return s.process(backend, frame, regions); }, stage_);
}

}  // namespace adhuc::features
