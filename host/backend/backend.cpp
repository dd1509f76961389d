#include "adhuc/backend.hpp"

#include <iostream>

#include "backend/cpu_backend.hpp"
#include "backend/fallback_backend.hpp"

#ifdef ADHUC_HAVE_OPENCL
#include "backend/opencl_backend.hpp"
#endif

namespace adhuc {

Backend::ResponseMaxima Backend::responseAndMaxima(const saliency::ResponseInput& response,
                                                   saliency::PassThroughWindow surface,
                                                   std::int64_t threshold, int radius) {
  ResponseMaxima out;
  out.response = saliencyResponse(response);
  out.maxima = localMaxima({out.response, response.history.at(response.centreFrame).depthM,
                            response.region, surface, threshold, radius});
  return out;
}

std::unique_ptr<Backend> makeCpuReferenceBackend() {
  return std::make_unique<CpuReferenceBackend>();
}

namespace {

std::string deviceList(const DeviceListing& listing) {
  if (listing.devices.empty()) return "there is none: " + listing.problem;
  std::string s = "the devices are:";
  for (const auto& d : listing.devices)
    s += "\n  opencl:" + std::to_string(d.index) + "  " + d.label() + " (" + d.type + ")";
  return s;
}

}  // namespace

namespace {
std::unique_ptr<Backend> makeUnwrapped(const DeviceSelection& selection);
}  // namespace

std::unique_ptr<Backend> makeBackend(const DeviceSelection& selection,
                                     const std::function<void(const std::string&)>& onFallback) {
  auto backend = makeUnwrapped(selection);
  if (selection.onDeviceError != DeviceErrorPolicy::UseCpu ||
      backend->kind() != BackendKind::OpenCl)
    return backend;
  auto notify = onFallback ? onFallback
                           : [](const std::string& m) { std::cerr << "adhuc: " << m << std::endl; };
  return std::make_unique<DeviceFallbackBackend>(std::move(backend), notify);
}

namespace {
std::unique_ptr<Backend> makeUnwrapped(const DeviceSelection& selection) {
  using Kind = DeviceSelection::Kind;
  if (selection.kind == Kind::Cpu) return makeCpuReferenceBackend();
#ifdef ADHUC_HAVE_OPENCL
  std::string problem;
  std::vector<opencl::DeviceEntry> devices = opencl::enumerateDevices(problem);
  if (devices.empty()) {
    if (selection.kind == Kind::Auto)
      return std::make_unique<CpuReferenceBackend>("chosen because " + problem);
    DeviceListing listing{{}, problem};
    throw DeviceNotFound("--device " + selection.toString() + ": no OpenCL device; " +
                         deviceList(listing));
  }
  std::size_t pick = 0;
  if (selection.index) {
    if (std::size_t(*selection.index) >= devices.size()) {
      DeviceListing listing;
      for (const auto& e : devices) listing.devices.push_back(e.info);
      throw DeviceNotFound("--device " + selection.toString() + ": there is no OpenCL device " +
                           std::to_string(*selection.index) + "; " + deviceList(listing));
    }
    pick = std::size_t(*selection.index);
  } else {
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (devices[i].info.type == "GPU") {
        pick = i;
        break;
      }
  }
  if (selection.kind != Kind::Auto) return std::make_unique<OpenClBackend>(devices[pick]);
  try {
    return std::make_unique<OpenClBackend>(devices[pick]);
  } catch (const Error& e) {
    return std::make_unique<CpuReferenceBackend>("chosen because OpenCL device " +
                                                 std::to_string(pick) + " failed: " + e.what());
  }
#else
  if (selection.kind == Kind::Auto)
    return std::make_unique<CpuReferenceBackend>("this build has no OpenCL support");
  throw DeviceNotFound("--device " + selection.toString() +
                       ": this build of adhuc has no OpenCL support (ADHUC_WITH_OPENCL=OFF)");
#endif
}
}  // namespace

}  // namespace adhuc
