#pragma once
#include "adhuc/backend.hpp"
#include "opencl/runtime.hpp"

namespace adhuc {

// The OpenCL path: kernels/*.cl on one device. Buffers are kept and reused
// between calls, so steady-state calls allocate nothing.
class OpenClBackend final : public Backend {
 public:
  explicit OpenClBackend(const opencl::DeviceEntry& device);
  BackendKind kind() const noexcept override { return BackendKind::OpenCl; }
  std::string description() const override;
  Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& input) override;

  opencl::Context& context() noexcept { return ctx_; }

 private:
  opencl::Context ctx_;
  opencl::ScratchBuffer channel_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer depth_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer taps_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer masked_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer rows_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer out_{CL_MEM_WRITE_ONLY};
};

}  // namespace adhuc
