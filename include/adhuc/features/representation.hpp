#pragma once
// A representation: a detector, a descriptor and a rule giving each feature
// to a person. Recognition trains and runs on the one a model names, so that
// AdHuC can be compared with the whole-frame representations the paper
// measures it against (Table I) through the same codebook and SVMs.
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "adhuc/features/dlmc_stip.hpp"
#include "adhuc/features/dstip.hpp"
#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/harris3d.hpp"
#include "adhuc/localization/baseline_localizer.hpp"

namespace adhuc::features {

enum class Representation {
  AdHuC,        // human-centred, adaptive (HumanCenteredFeatures): the paper's method
  DepthCuboid,  // Dollar's cuboids on depth over whole frames (WholeFrameCuboidFeatures)
  ColorCuboid,  // the same on intensity; needs color frames
  // AdHuC's ablations (the paper's sec. V discussion), each one change:
  AdHuCNoPassThrough,  // delta = 8 m: the pass-through keeps every depth
  AdHuCFixedSupport,   // every support sized as at 3 m (no eq. 11 adaptation)
  AdHuCIntensity,      // alpha = 0: intensity alone; needs color frames
  AdHuCDepth,          // alpha = 1: depth alone
  // Laptev's space-time Harris corners over whole frames (Harris3dFeatures):
  DepthHarris3D,
  ColorHarris3D,  // on luma; needs color frames
  // Zhang and Parker's 4D-LST: the cuboid response on color and depth
  // together (eq. 6, alpha 0.5) over whole frames, fixed cuboids; needs color
  ColorDepth4dLst,
  // Xia and Aggarwal's DSTIP: depth cuboids with noise suppression, support
  // size from the depth at the point after detection (DstipFeatures)
  Dstip,
  // Ni et al.'s DLMC-STIP: color Harris3D points, one bag of words per depth
  // layer (DlmcStipFeatures); needs color
  DlmcStip,
};

// "adhuc", "depth-cuboid", "color-cuboid", "adhuc-no-pass-through",
// "adhuc-fixed-support", "adhuc-intensity", "adhuc-depth", "depth-harris3d",
// "color-harris3d", "4d-lst", "dstip", "dlmc-stip".
std::string representationName(Representation r);
// Throws InvalidArgument naming the known ones.
Representation representationNamed(const std::string& name);
// Whether its supports are whole-frame cuboids of a fixed side
// (HumanCenteredFeatures::Parameters::cuboidSideSigmas): the cuboids, 4D-LST.
bool representationUsesCuboidSide(Representation r) noexcept;
// Whether its points are Laptev's space-time corners described over
// HumanCenteredFeatures::Parameters::harris3dSideSigmas: the Harris3D rows,
// DLMC-STIP.
bool representationUsesHarrisSide(Representation r) noexcept;
// Whether it needs color frames (and so refuses depth-only input).
bool representationNeedsColor(Representation r) noexcept;
// The cuboids, 4D-LST, Harris3D, DSTIP and DLMC-STIP: detectors over whole
// frames that do not know where people are.
bool representationIsWholeFrame(Representation r) noexcept;
// How many bags of words a person's histogram concatenates (words x this
// bins): DLMC-STIP's depth layers, 1 for every other representation.
int histogramChannels(Representation r) noexcept;
// Table I's protocol: the whole-frame representations get the paper's
// baseline localizer (HOG sliding windows, "so that they can do ARMI at
// all"), AdHuC and its ablations their own.
localization::LocalizerKind paperLocalizer(Representation r) noexcept;
// Every representation, in the order above.
std::vector<Representation> allRepresentations();

// AdHuC's parameters as the representation runs them (an ablation changes
// one; the others take them as they are). Idempotent.
HumanCenteredFeatures::Parameters representationParameters(
    Representation r, HumanCenteredFeatures::Parameters parameters);

// The feature stage of a representation, with AdHuC's parameters (the
// cuboids take its detection scales and threshold; alpha is theirs; Harris3D
// has its own, Harris3dParameters).
class PersonFeatures {
 public:
  PersonFeatures(Representation representation,
                 const HumanCenteredFeatures::Parameters& parameters);
  Representation representation() const noexcept { return representation_; }
  int latencyFrames() const noexcept;
  // As HumanCenteredFeatures::process: features of frame t - latencyFrames().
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
  Representation representation_;
  std::variant<HumanCenteredFeatures, WholeFrameCuboidFeatures, Harris3dFeatures, DstipFeatures,
               DlmcStipFeatures>
      stage_;
};

}  // namespace adhuc::features
