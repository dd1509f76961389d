#include "adhuc/device.hpp"

#include <charconv>
#include <cstdlib>

#include "adhuc/error.hpp"

#ifdef ADHUC_HAVE_OPENCL
#include "opencl/runtime.hpp"
#endif

namespace adhuc {

DeviceSelection DeviceSelection::parse(std::string_view text) {
  DeviceSelection s;
  if (text == "auto") return s;
  if (text == "cpu") {
    s.kind = Kind::Cpu;
    return s;
  }
  if (text == "opencl") {
    s.kind = Kind::OpenCl;
    return s;
  }
  if (text.starts_with("opencl:")) {
    const std::string_view num = text.substr(7);
    int n = -1;
    const auto [end, ec] = std::from_chars(num.data(), num.data() + num.size(), n);
    if (ec == std::errc() && end == num.data() + num.size() && !num.empty() && n >= 0) {
      s.kind = Kind::OpenCl;
      s.index = n;
      return s;
    }
  }
  throw InvalidArgument("device '" + std::string(text) +
                        "' is not one of: cpu, opencl, opencl:N (N >= 0), auto");
}

DeviceErrorPolicy DeviceSelection::parsePolicy(std::string_view text) {
  if (text == "fail") return DeviceErrorPolicy::Fail;
  if (text == "cpu") return DeviceErrorPolicy::UseCpu;
  throw InvalidArgument("on device error: '" + std::string(text) +
                        "' is not one of: fail (stop with the device's error), cpu (go on with "
                        "the CPU reference)");
}

DeviceSelection DeviceSelection::fromEnvironment() {
  DeviceSelection s;
  const char* v = std::getenv(kEnvironmentVariable);
  try {
    if (v && *v) s = parse(v);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(kEnvironmentVariable) + ": " + e.what());
  }
  const char* p = std::getenv(kOnDeviceErrorVariable);
  try {
    if (p && *p) s.onDeviceError = parsePolicy(p);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(kOnDeviceErrorVariable) + ": " + e.what());
  }
  return s;
}

std::string DeviceSelection::toString() const {
  switch (kind) {
    case Kind::Auto:
      return "auto";
    case Kind::Cpu:
      return "cpu";
    case Kind::OpenCl:
      return index ? "opencl:" + std::to_string(*index) : "opencl";
  }
  return "auto";
}

std::string OpenClDeviceInfo::label() const { return platform + " / " + name; }

DeviceListing listOpenClDevices() {
  DeviceListing listing;
#ifdef ADHUC_HAVE_OPENCL
  try {
    for (auto& e : opencl::enumerateDevices(listing.problem)) listing.devices.push_back(e.info);
  } catch (const std::exception& e) {
    listing.problem = e.what();
  }
#else
  listing.problem = "this build of adhuc has no OpenCL support (ADHUC_WITH_OPENCL=OFF)";
#endif
  return listing;
}

}  // namespace adhuc
