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

}  // namespace adhuc
