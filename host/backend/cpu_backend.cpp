#include "backend/cpu_backend.hpp"

namespace adhuc {

std::string CpuReferenceBackend::description() const {
  std::string d = "CPU reference (scalar C++)";
  if (!note_.empty()) d += "; " + note_;
  return d;
}

Image<std::int32_t> CpuReferenceBackend::spatialSaliencyFilter(
    const saliency::SpatialFilterInput& input) {
  return saliency::spatialFilterReference(input);
}

Image<std::int64_t> CpuReferenceBackend::saliencyResponse(const saliency::ResponseInput& input) {
  return saliency::saliencyResponseReference(input);
}

Image<std::uint8_t> CpuReferenceBackend::localMaxima(const saliency::LocalMaximaInput& input) {
  return saliency::localMaximaReference(input);
}

Image<std::int64_t> CpuReferenceBackend::hog3dBinning(const description::Hog3dInput& input) {
  return description::hog3dBinningReference(input);
}

Image<std::int64_t> CpuReferenceBackend::nearestWord(const recognition::NearestWordInput& input) {
  return recognition::nearestWordReference(input);
}

Image<float> CpuReferenceBackend::chiSquaredDistances(const recognition::ChiSquaredInput& input) {
  return recognition::chiSquaredReference(input);
}

}  // namespace adhuc
