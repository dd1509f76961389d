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

DeviceSelection DeviceSelection::fromEnvironment() {
  const char* v = std::getenv(kEnvironmentVariable);
  if (!v || !*v) return {};
  try {
    return parse(v);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(kEnvironmentVariable) + ": " + e.what());
  }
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
