#pragma once
#include <string>

#include "adhuc/backend.hpp"

namespace adhuc {

// The CPU reference path: each operation calls its plain scalar reference.
class CpuReferenceBackend final : public Backend {
 public:
  // `note`, if not empty, is appended to the description (why this path ran).
  explicit CpuReferenceBackend(std::string note = {}) : note_(std::move(note)) {}
  BackendKind kind() const noexcept override { return BackendKind::CpuReference; }
  std::string description() const override;
  Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& input) override;
  Image<std::int64_t> saliencyResponse(const saliency::ResponseInput& input) override;
  Image<std::uint8_t> localMaxima(const saliency::LocalMaximaInput& input) override;
  Image<std::int64_t> hog3dBinning(const description::Hog3dInput& input) override;
  Image<std::int64_t> nearestWord(const recognition::NearestWordInput& input) override;
  Image<float> chiSquaredDistances(const recognition::ChiSquaredInput& input) override;

 private:
  std::string note_;
};

}  // namespace adhuc
