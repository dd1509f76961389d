#pragma once
// A representation: a detector, a descriptor and a rule giving each feature
// to a person. Recognition trains and runs on the one a model names, so that
// AdHuC can be compared with the whole-frame representations the paper
// measures it against (Table I) through the same codebook and SVMs.
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"

namespace adhuc::features {

enum class Representation {
  AdHuC,        // human-centred, adaptive (HumanCenteredFeatures): the paper's method
  DepthCuboid,  // Dollar's cuboids on depth over whole frames (WholeFrameCuboidFeatures)
  ColorCuboid,  // the same on intensity; needs color frames
};

// "adhuc", "depth-cuboid", "color-cuboid".
std::string representationName(Representation r);
// Throws InvalidArgument naming the known ones.
Representation representationNamed(const std::string& name);

// The feature stage of a representation, with AdHuC's parameters (the
// cuboids take its detection scales and threshold; alpha is theirs).
class PersonFeatures {
 public:
  PersonFeatures(Representation representation,
                 const HumanCenteredFeatures::Parameters& parameters);
  Representation representation() const noexcept { return representation_; }
  int latencyFrames() const noexcept;
  // As HumanCenteredFeatures::process: features of frame t - latencyFrames().
  std::vector<Feature> process(Backend& backend, const RgbdFrame& frame,
                               std::span<const tracking::AffiliationRegion> regions);

 private:
  Representation representation_;
  std::variant<HumanCenteredFeatures, WholeFrameCuboidFeatures> stage_;
};

}  // namespace adhuc::features
