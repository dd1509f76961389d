#pragma once
// --on-device-error cpu: an OpenCL backend that, when its device fails
// mid-run (a program that does not build, an enqueue error, a lost device),
// says so once and runs that operation and every later one on the CPU
// reference instead. The CPU reference gives the same bytes as a working
// device (the conformance suite's claim), so the results stay exactly what
// they would have been; only speed is lost. It does not go back to the
// device: a device that failed once is not trusted again in this run.
#include <functional>
#include <memory>
#include <string>

#include "adhuc/backend.hpp"

namespace adhuc {

class DeviceFallbackBackend final : public Backend {
 public:
  using Notify = std::function<void(const std::string& message)>;
  DeviceFallbackBackend(std::unique_ptr<Backend> device, Notify notify);

  BackendKind kind() const noexcept override { return active().kind(); }
  std::string description() const override;
  Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& in) override;
  Image<std::int64_t> saliencyResponse(const saliency::ResponseInput& in) override;
  Image<std::uint8_t> localMaxima(const saliency::LocalMaximaInput& in) override;
  ResponseMaxima responseAndMaxima(const saliency::ResponseInput& in,
                                   saliency::PassThroughWindow surface, std::int64_t threshold,
                                   int radius) override;
  Image<std::int64_t> hog3dBinning(const description::Hog3dInput& in) override;
  Image<std::int64_t> nearestWord(const recognition::NearestWordInput& in) override;
  Image<float> chiSquaredDistances(const recognition::ChiSquaredInput& in) override;

  bool fellBack() const noexcept { return cpu_ != nullptr; }

 private:
  const Backend& active() const { return cpu_ ? *cpu_ : *device_; }
  template <class Call>
  auto guarded(const char* operation, Call call);

  std::unique_ptr<Backend> device_, cpu_;
  std::string deviceDescription_, failure_;
  Notify notify_;
};

}  // namespace adhuc
