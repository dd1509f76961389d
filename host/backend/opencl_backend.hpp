#pragma once
#include <vector>

#include "adhuc/backend.hpp"
#include "opencl/runtime.hpp"

namespace adhuc {

namespace detail {
class HostStaging;  // opencl_backend.cpp: host tables kept alive for the queue
}

// The OpenCL path: kernels/*.cl on one device. Buffers are kept and reused
// between calls, so steady-state calls allocate nothing.
class OpenClBackend final : public Backend {
 public:
  explicit OpenClBackend(const opencl::DeviceEntry& device);
  BackendKind kind() const noexcept override { return BackendKind::OpenCl; }
  std::string description() const override;
  Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& input) override;
  Image<std::int64_t> saliencyResponse(const saliency::ResponseInput& input) override;
  Image<std::uint8_t> localMaxima(const saliency::LocalMaximaInput& input) override;
  ResponseMaxima responseAndMaxima(const saliency::ResponseInput& response,
                                   saliency::PassThroughWindow surface, std::int64_t threshold,
                                   int radius) override;
  Image<std::int64_t> hog3dBinning(const description::Hog3dInput& input) override;
  Image<std::int64_t> nearestWord(const recognition::NearestWordInput& input) override;
  Image<float> chiSquaredDistances(const recognition::ChiSquaredInput& input) override;

  opencl::Context& context() noexcept { return ctx_; }

 private:
  // The device copy of a FrameHistory: slot = frame index mod capacity; a
  // frame is uploaded the first time an operation needs it, so in steady
  // state each frame crosses to the device once, whoever reads it.
  struct DeviceFrames {
    std::uint64_t generation = 0;
    int capacity = 0, width = 0, height = 0;
    bool color = false;
    std::vector<std::int64_t> slotFrame;
    opencl::BufferHandle intensity, depthCm, depthM;
  };
  // The response kernels of `in` enqueued (nothing read back): R lies in
  // response_, `stride` longs a row; the ring holds the region's frames.
  struct EnqueuedResponse {
    cl_mem result = nullptr;
    std::size_t stride = 0;
    DeviceFrames* ring = nullptr;
  };
  EnqueuedResponse enqueueResponse(const saliency::ResponseInput& in, detail::HostStaging& staging);
  // R of an enqueued response into `out` (region-sized).
  void readResponse(const EnqueuedResponse& r, Image<std::int64_t>& out, cl_bool blocking);
  // The local-maxima kernel over R (`stride` longs a row) and a depth image
  // at `depthOffset` floats, `depthStride` a row, into flags_.
  cl_mem enqueueMaxima(cl_mem response, int stride, cl_mem depth, int depthOffset, int depthStride,
                       int width, int height, saliency::PassThroughWindow surface,
                       std::int64_t threshold, int radius);
  // Makes frames [first, last] of `history` resident; returns the ring.
  DeviceFrames& residentFrames(const saliency::FrameHistory& history, std::int64_t first,
                               std::int64_t last);

  opencl::Context ctx_;
  DeviceFrames frames_;
  opencl::ScratchBuffer frameTable_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer evenTaps_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer oddTaps_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer nearTable_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer farTable_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer planes_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer response_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer flags_{CL_MEM_WRITE_ONLY};
  opencl::ScratchBuffer supports_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer normals_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer bins_{CL_MEM_WRITE_ONLY};
  // The last descriptor matrix, row-major, kept while its generation
  // lasts (k-means asks for it once per seeding step and iteration).
  std::uint64_t descriptorGeneration_ = 0;
  opencl::BufferHandle descriptors_;
  // The last codebook, transposed into blocks (and its norms), kept while
  // its generation lasts.
  std::uint64_t wordsGeneration_ = 0;
  opencl::ScratchBuffer words_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer wordNorms_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer firstWord_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer nearest_{CL_MEM_WRITE_ONLY};
  opencl::ScratchBuffer histA_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer histB_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer distances_{CL_MEM_WRITE_ONLY};
  opencl::ScratchBuffer channel_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer depth_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer taps_{CL_MEM_READ_ONLY};
  opencl::ScratchBuffer masked_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer rows_{CL_MEM_READ_WRITE};
  opencl::ScratchBuffer out_{CL_MEM_WRITE_ONLY};
};

}  // namespace adhuc
