#include "adhuc/features/representation.hpp"

#include "adhuc/error.hpp"

namespace adhuc::features {

namespace {

constexpr std::pair<Representation, const char*> kNames[] = {
    {Representation::AdHuC, "adhuc"},
    {Representation::DepthCuboid, "depth-cuboid"},
    {Representation::ColorCuboid, "color-cuboid"},
    {Representation::AdHuCNoPassThrough, "adhuc-no-pass-through"},
    {Representation::AdHuCFixedSupport, "adhuc-fixed-support"},
    {Representation::AdHuCIntensity, "adhuc-intensity"},
    {Representation::AdHuCDepth, "adhuc-depth"},
    {Representation::DepthHarris3D, "depth-harris3d"},
    {Representation::ColorHarris3D, "color-harris3d"},
    {Representation::ColorDepth4dLst, "4d-lst"},
    {Representation::Dstip, "dstip"},
    {Representation::DlmcStip, "dlmc-stip"},
};

bool isCuboid(Representation r) {
  return r == Representation::DepthCuboid || r == Representation::ColorCuboid ||
         r == Representation::ColorDepth4dLst;
}

// The cuboid response's channel weight (eq. 6): depth, intensity, or both
// alike as 4D-LST combines them (Zhang and Parker, IROS 2011).
double cuboidAlpha(Representation r) {
  return r == Representation::DepthCuboid ? 1.0 : r == Representation::ColorCuboid ? 0.0 : 0.5;
}

// Depth-Harris3D reads depth; Color-Harris3D and DLMC-STIP (its color
// STIPs, include/adhuc/features/dlmc_stip.hpp) luma.
Harris3dFeatures::Parameters harris3dParameters(Representation r,
                                                const HumanCenteredFeatures::Parameters& p) {
  Harris3dFeatures::Parameters h;
  h.detection = p.harris3d;
  h.detection.depth = r == Representation::DepthHarris3D;
  h.sideSigmas = p.harris3dSideSigmas;
  h.framesTaus = p.harris3dFramesTaus;
  h.describe = p.describe;
  return h;
}

std::variant<HumanCenteredFeatures, WholeFrameCuboidFeatures, Harris3dFeatures, DstipFeatures,
             DlmcStipFeatures>
makeStage(Representation r, const HumanCenteredFeatures::Parameters& p) {
  if (r == Representation::DlmcStip) {
    DlmcStipFeatures::Parameters d;
    d.harris = harris3dParameters(r, p);
    return DlmcStipFeatures(d);
  }
  if (r == Representation::Dstip) {
    DstipFeatures::Parameters d;
    d.detection = p.detection;
    d.support = p.support;
    d.describe = p.describe;
    return DstipFeatures(d);
  }
  if (r == Representation::DepthHarris3D || r == Representation::ColorHarris3D) {
    return Harris3dFeatures(harris3dParameters(r, p));
  }
  if (!isCuboid(r)) return HumanCenteredFeatures(representationParameters(r, p));
  WholeFrameCuboidFeatures::Parameters c;
  c.detection = p.detection;
  c.detection.alpha = cuboidAlpha(r);
  c.describe = p.describe;
  c.sideSigmas = p.cuboidSideSigmas;
  return WholeFrameCuboidFeatures(c);
}

}  // namespace

std::string representationName(Representation r) {
  for (const auto& [value, name] : kNames)
    if (value == r) return name;
  throw InvalidArgument("unknown representation " + std::to_string(int(r)));
}

bool representationUsesCuboidSide(Representation r) noexcept { return isCuboid(r); }

bool representationUsesHarrisSide(Representation r) noexcept {
  return r == Representation::DepthHarris3D || r == Representation::ColorHarris3D ||
         r == Representation::DlmcStip;
}

bool representationNeedsColor(Representation r) noexcept {
  return r == Representation::ColorCuboid || r == Representation::AdHuCIntensity ||
         r == Representation::ColorHarris3D || r == Representation::ColorDepth4dLst ||
         r == Representation::DlmcStip;
}

bool representationIsWholeFrame(Representation r) noexcept {
  return isCuboid(r) || r == Representation::DepthHarris3D || r == Representation::ColorHarris3D ||
         r == Representation::Dstip || r == Representation::DlmcStip;
}

int histogramChannels(Representation r) noexcept {
  return r == Representation::DlmcStip ? DlmcStipFeatures::Parameters{}.layers : 1;
}

localization::LocalizerKind paperLocalizer(Representation r) noexcept {
  return representationIsWholeFrame(r) ? localization::LocalizerKind::Baseline
                                       : localization::LocalizerKind::AdHuC;
}

std::vector<Representation> allRepresentations() {
  std::vector<Representation> out;
  for (const auto& [value, name] : kNames) out.push_back(value);
  return out;
}

HumanCenteredFeatures::Parameters representationParameters(Representation r,
                                                           HumanCenteredFeatures::Parameters p) {
  switch (r) {
    case Representation::AdHuCNoPassThrough:
      p.detection.deltaM = 8.0;  // the sensor's whole range either side of z_h
      break;
    case Representation::AdHuCFixedSupport:
      p.support.fixedSupportDepthM = 3.0;  // docs/features.md's fixed-size comparison
      break;
    case Representation::AdHuCIntensity:
      p.detection.alpha = 0.0;
      break;
    case Representation::AdHuCDepth:
      p.detection.alpha = 1.0;
      break;
    default:
      break;
  }
  return p;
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
                                             std::span<const tracking::AffiliationRegion> regions,
                                             saliency::ChannelFrame channels) {
  // Depth-only input would silently turn intensity features into depth ones.
  if (representationNeedsColor(representation_) && !frame.hasColor())
    throw InvalidArgument(representationName(representation_) + " needs color frames; frame " +
                          std::to_string(frame.index) + " has depth only");
  return std::visit(
      [&](auto& s) { return s.process(backend, frame, regions, std::move(channels)); }, stage_);
}

}  // namespace adhuc::features
