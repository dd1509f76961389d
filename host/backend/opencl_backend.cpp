#include "backend/opencl_backend.hpp"

#include <array>

#include "adhuc/kernel_abi.h"

namespace adhuc {

namespace {

using opencl::check;

// Work-group shape for the 2D kernels; the global size is rounded up and the
// kernels return early outside the image. 16x16 measured best or tied on
// PoCL here among 4x16 to 32x4 (docs/benchmarks.md) and is a common GPU shape.
constexpr std::size_t kGroupX = 16;
constexpr std::size_t kGroupY = 16;

std::size_t roundUp(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

// Sets every argument of `k`, in order.
template <class... Args>
void setArgs(cl_kernel k, const Args&... args) {
  cl_uint index = 0;
  (check(clSetKernelArg(k, index++, sizeof(Args), &args), "clSetKernelArg"), ...);
}

void enqueue2d(opencl::Context& ctx, cl_kernel k, std::size_t width, std::size_t height) {
  std::size_t lx = kGroupX, ly = kGroupY;
  std::size_t kmax = 0;
  check(clGetKernelWorkGroupInfo(k, ctx.device(), CL_KERNEL_WORK_GROUP_SIZE, sizeof kmax, &kmax,
                                 nullptr),
        "clGetKernelWorkGroupInfo");
  while (lx * ly > kmax && ly > 1) ly /= 2;
  while (lx * ly > kmax && lx > 1) lx /= 2;
  const std::array<std::size_t, 2> local{lx, ly};
  const std::array<std::size_t, 2> global{roundUp(width, lx), roundUp(height, ly)};
  check(clEnqueueNDRangeKernel(ctx.queue(), k, 2, nullptr, global.data(), local.data(), 0, nullptr,
                               nullptr),
        "clEnqueueNDRangeKernel");
}

// Copies `region` of a dense frame into a dense region-sized device buffer.
template <class T>
void writeRegion(opencl::Context& ctx, cl_mem buffer, const Image<T>& frame, const Rect& region) {
  const std::array<std::size_t, 3> bufferOrigin{0, 0, 0};
  const std::array<std::size_t, 3> hostOrigin{std::size_t(region.x) * sizeof(T),
                                              std::size_t(region.y), 0};
  const std::array<std::size_t, 3> extent{std::size_t(region.width) * sizeof(T),
                                          std::size_t(region.height), 1};
  check(clEnqueueWriteBufferRect(ctx.queue(), buffer, CL_FALSE, bufferOrigin.data(),
                                 hostOrigin.data(), extent.data(), extent[0], 0,
                                 std::size_t(frame.width()) * sizeof(T), 0, frame.data(), 0,
                                 nullptr, nullptr),
        "clEnqueueWriteBufferRect");
}

}  // namespace

OpenClBackend::OpenClBackend(const opencl::DeviceEntry& device) : ctx_(device) {}

std::string OpenClBackend::description() const {
  const auto& i = ctx_.info();
  return "OpenCL " + std::to_string(i.index) + ": " + i.label() + " (" + i.version + ", driver " +
         i.driverVersion + ")";
}

Image<std::int32_t> OpenClBackend::spatialSaliencyFilter(const saliency::SpatialFilterInput& in) {
  in.validate();
  const int w = in.region.width, h = in.region.height;
  Image<std::int32_t> out(std::max(w, 0), std::max(h, 0));
  if (in.region.empty()) return out;

  const std::size_t vw = ADHUC_SPATIAL_VECTOR_WIDTH;
  const std::size_t r = std::size_t(in.taps.radius);
  const std::size_t stride = roundUp(std::size_t(w), vw);
  const std::size_t px = std::size_t(w) * std::size_t(h);
  cl_mem channel = channel_.get(ctx_, px * sizeof(std::uint16_t));
  cl_mem depth = depth_.get(ctx_, px * sizeof(float));
  cl_mem taps = taps_.get(ctx_, in.taps.q15.size() * sizeof(std::int32_t));
  cl_mem masked = masked_.get(ctx_, (stride + 2 * r) * std::size_t(h) * sizeof(std::int32_t));
  cl_mem rows = rows_.get(ctx_, stride * (std::size_t(h) + 2 * r) * sizeof(std::int32_t));
  cl_mem result = out_.get(ctx_, stride * std::size_t(h) * sizeof(std::int32_t));

  writeRegion(ctx_, channel, in.channel, in.region);
  writeRegion(ctx_, depth, in.depth, in.region);
  check(clEnqueueWriteBuffer(ctx_.queue(), taps, CL_FALSE, 0,
                             in.taps.q15.size() * sizeof(std::int32_t), in.taps.q15.data(), 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");

  const cl_int cw = w, ch = h, cstride = cl_int(stride), radius = in.taps.radius;
  cl_kernel km = ctx_.kernel("saliency_spatial", "saliency_spatial_mask");
  setArgs(km, channel, depth, cw, ch, cstride, cl_float(in.window.nearM), cl_float(in.window.farM),
          radius, masked);
  enqueue2d(ctx_, km, stride + 2 * r, std::size_t(h));

  cl_kernel kx = ctx_.kernel("saliency_spatial", "saliency_spatial_x");
  setArgs(kx, masked, ch, cstride, taps, radius, rows);
  enqueue2d(ctx_, kx, stride / vw, std::size_t(h) + 2 * r);

  cl_kernel ky = ctx_.kernel("saliency_spatial", "saliency_spatial_y");
  setArgs(ky, rows, ch, cstride, taps, radius, result);
  enqueue2d(ctx_, ky, stride / vw, std::size_t(h));

  // The blocking read also waits for the writes and kernels (in-order queue).
  const std::array<std::size_t, 3> origin{0, 0, 0};
  const std::array<std::size_t, 3> extent{std::size_t(w) * sizeof(std::int32_t), std::size_t(h), 1};
  check(clEnqueueReadBufferRect(ctx_.queue(), result, CL_TRUE, origin.data(), origin.data(),
                                extent.data(), stride * sizeof(std::int32_t), 0, extent[0], 0,
                                out.data(), 0, nullptr, nullptr),
        "clEnqueueReadBufferRect");
  return out;
}

}  // namespace adhuc
