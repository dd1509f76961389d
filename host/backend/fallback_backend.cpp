#include "backend/fallback_backend.hpp"

#include "backend/cpu_backend.hpp"

namespace adhuc {

DeviceFallbackBackend::DeviceFallbackBackend(std::unique_ptr<Backend> device, Notify notify)
    : device_(std::move(device)),
      deviceDescription_(device_->description()),
      notify_(std::move(notify)) {}

std::string DeviceFallbackBackend::description() const {
  if (cpu_) return cpu_->description();
  return deviceDescription_ + "; on a device error: the CPU reference (--on-device-error cpu)";
}

template <class Call>
auto DeviceFallbackBackend::guarded(const char* operation, Call call) {
  if (!cpu_) {
    try {
      return call(*device_);
    } catch (const OpenClError& e) {
      // Only device failures: InvalidArgument and the like are the caller's
      // and would fail the same way on the CPU.
      failure_ = std::string(operation) + ": " + e.what();
      cpu_ = std::make_unique<CpuReferenceBackend>("after " + deviceDescription_ + " failed in " +
                                                   failure_);
      if (notify_)
        notify_(deviceDescription_ + " failed in " + failure_ +
                "; this and every later operation run on the CPU reference, which gives the "
                "same results (--on-device-error cpu)");
    }
  }
  return call(*cpu_);
}

Image<std::int32_t> DeviceFallbackBackend::spatialSaliencyFilter(
    const saliency::SpatialFilterInput& in) {
  return guarded("spatial saliency filter",
                 [&](Backend& b) { return b.spatialSaliencyFilter(in); });
}
Image<std::int64_t> DeviceFallbackBackend::saliencyResponse(const saliency::ResponseInput& in) {
  return guarded("saliency response", [&](Backend& b) { return b.saliencyResponse(in); });
}
Image<std::uint8_t> DeviceFallbackBackend::localMaxima(const saliency::LocalMaximaInput& in) {
  return guarded("local maxima", [&](Backend& b) { return b.localMaxima(in); });
}
Backend::ResponseMaxima DeviceFallbackBackend::responseAndMaxima(
    const saliency::ResponseInput& in, saliency::PassThroughWindow surface, std::int64_t threshold,
    int radius) {
  return guarded("saliency response and local maxima",
                 [&](Backend& b) { return b.responseAndMaxima(in, surface, threshold, radius); });
}
Image<std::int64_t> DeviceFallbackBackend::hog3dBinning(const description::Hog3dInput& in) {
  return guarded("HOG3D binning", [&](Backend& b) { return b.hog3dBinning(in); });
}
Image<std::int64_t> DeviceFallbackBackend::nearestWord(const recognition::NearestWordInput& in) {
  return guarded("nearest word", [&](Backend& b) { return b.nearestWord(in); });
}
Image<float> DeviceFallbackBackend::chiSquaredDistances(const recognition::ChiSquaredInput& in) {
  return guarded("chi-squared distances", [&](Backend& b) { return b.chiSquaredDistances(in); });
}

}  // namespace adhuc
