#include "backend/opencl_backend.hpp"

#include <array>

namespace adhuc {

namespace {

using opencl::check;

// Work-group shape for 2D image kernels: wide in x so that rows are read
// contiguously (and PoCL vectorizes along x); the global size is rounded up
// and the kernels return early outside the image.
constexpr std::size_t kGroupX = 32;
constexpr std::size_t kGroupY = 4;

std::size_t roundUp(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

template <class T>
void setArg(cl_kernel k, cl_uint index, const T& value) {
  check(clSetKernelArg(k, index, sizeof(T), &value), "clSetKernelArg");
}

void enqueue2d(opencl::Context& ctx, cl_kernel k, int width, int height) {
  std::size_t lx = kGroupX, ly = kGroupY;
  std::size_t kmax = 0;
  check(clGetKernelWorkGroupInfo(k, ctx.device(), CL_KERNEL_WORK_GROUP_SIZE, sizeof kmax, &kmax,
                                 nullptr),
        "clGetKernelWorkGroupInfo");
  while (lx * ly > kmax && ly > 1) ly /= 2;
  while (lx * ly > kmax && lx > 1) lx /= 2;
  const std::array<std::size_t, 2> local{lx, ly};
  const std::array<std::size_t, 2> global{roundUp(std::size_t(width), lx),
                                          roundUp(std::size_t(height), ly)};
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

  const std::size_t px = std::size_t(w) * std::size_t(h);
  cl_mem channel = channel_.get(ctx_, px * sizeof(std::uint16_t));
  cl_mem depth = depth_.get(ctx_, px * sizeof(float));
  cl_mem taps = taps_.get(ctx_, in.taps.q15.size() * sizeof(std::int32_t));
  cl_mem rows = rows_.get(ctx_, px * sizeof(std::int32_t));
  cl_mem result = out_.get(ctx_, px * sizeof(std::int32_t));

  writeRegion(ctx_, channel, in.channel, in.region);
  writeRegion(ctx_, depth, in.depth, in.region);
  check(clEnqueueWriteBuffer(ctx_.queue(), taps, CL_FALSE, 0,
                             in.taps.q15.size() * sizeof(std::int32_t), in.taps.q15.data(), 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");

  const cl_int cw = w, ch = h, radius = in.taps.radius;
  cl_kernel kx = ctx_.kernel("saliency_spatial", "saliency_spatial_x");
  setArg(kx, 0, channel);
  setArg(kx, 1, depth);
  setArg(kx, 2, cw);
  setArg(kx, 3, ch);
  setArg(kx, 4, cl_float(in.window.nearM));
  setArg(kx, 5, cl_float(in.window.farM));
  setArg(kx, 6, taps);
  setArg(kx, 7, radius);
  setArg(kx, 8, rows);
  enqueue2d(ctx_, kx, w, h);

  cl_kernel ky = ctx_.kernel("saliency_spatial", "saliency_spatial_y");
  setArg(ky, 0, rows);
  setArg(ky, 1, cw);
  setArg(ky, 2, ch);
  setArg(ky, 3, taps);
  setArg(ky, 4, radius);
  setArg(ky, 5, result);
  enqueue2d(ctx_, ky, w, h);

  // The blocking read also waits for the writes (the queue is in order).
  check(clEnqueueReadBuffer(ctx_.queue(), result, CL_TRUE, 0, out.sizeBytes(), out.data(), 0,
                            nullptr, nullptr),
        "clEnqueueReadBuffer");
  return out;
}

}  // namespace adhuc
