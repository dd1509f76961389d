#pragma once
// The device a benchmark row runs on: "cpu" rows on the CPU reference;
// "opencl" rows on ADHUC_DEVICE where it names an OpenCL device
// (`opencl:N`; `adhuc devices` lists them), else on `opencl`, the first GPU
// or else device 0, as the engine's own default picks.
#include <cstdlib>
#include <string_view>

#include "adhuc/device.hpp"

namespace adhuc::bench {

inline DeviceSelection deviceFor(std::string_view row) {
  if (row == "opencl") {
    const char* chosen = std::getenv(DeviceSelection::kEnvironmentVariable);
    if (chosen && *chosen) {
      const DeviceSelection s = DeviceSelection::parse(chosen);  // InvalidArgument if malformed
      if (s.kind == DeviceSelection::Kind::OpenCl) return s;
    }
  }
  return DeviceSelection::parse(row);
}

}  // namespace adhuc::bench
