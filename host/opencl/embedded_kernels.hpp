#pragma once
// The kernels/*.cl sources, embedded at build time (cmake/EmbedKernels.cmake),
// with include/adhuc/kernel_abi.h pasted in.
#include <string_view>
#include <vector>

namespace adhuc::opencl {

struct EmbeddedKernelSource {
  std::string_view name;  // file stem: "spatial_filter"
  std::string_view source;
};

const std::vector<EmbeddedKernelSource>& embeddedKernelSources();

}  // namespace adhuc::opencl
