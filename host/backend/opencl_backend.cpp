#include "backend/opencl_backend.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <vector>

#include "adhuc/kernel_abi.h"
#include "opencl/build_options.hpp"

namespace adhuc {

namespace detail {

// One operation's host side of the queue. Non-blocking writes read host
// memory until the device has copied it, so a table the operation builds for
// the device is made here (`stage`) and lives as long as this object. Leaving
// by an exception (an enqueue or build failing half way) first waits for what
// was already queued, and only then frees the staged tables: with the tables
// as plain locals they were freed by the unwinding before any drain could run,
// found by AddressSanitizer as a use-after-free in PoCL's thread under an
// injected enqueue failure (Cli.ADeviceFailingMidRun..., tests/test_cli.cpp).
// On the normal path every operation ends with a blocking read, which in the
// in-order queue completes every earlier write.
class HostStaging {
 public:
  explicit HostStaging(cl_command_queue q) : q_(q), exceptions_(std::uncaught_exceptions()) {}
  ~HostStaging() {
    if (std::uncaught_exceptions() > exceptions_) clFinish(q_);  // its own error: already failing
  }
  HostStaging(const HostStaging&) = delete;
  HostStaging& operator=(const HostStaging&) = delete;

  template <class T>
  std::vector<T>& stage(std::size_t n, T value = T{}) {
    auto v = std::make_shared<std::vector<T>>(n, value);
    std::vector<T>& ref = *v;
    kept_.push_back(std::move(v));
    return ref;
  }

 private:
  cl_command_queue q_;
  int exceptions_;
  std::vector<std::shared_ptr<void>> kept_;  // destroyed after the drain above
};

}  // namespace detail

namespace {

using detail::HostStaging;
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

template <class T>
void writeAll(opencl::Context& ctx, cl_mem buffer, const std::vector<T>& v) {
  if (v.empty()) return;
  check(clEnqueueWriteBuffer(ctx.queue(), buffer, CL_FALSE, 0, v.size() * sizeof(T), v.data(), 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

// A fixed local size (PoCL compiles a work-group function per local size:
// letting it choose from the global size would compile anew for each region
// size). The kernels return early outside their range.
void enqueue3d(opencl::Context& ctx, cl_kernel k, std::size_t x, std::size_t y, std::size_t z,
               std::array<std::size_t, 3> local) {
  const std::array<std::size_t, 3> global{roundUp(x, local[0]), roundUp(y, local[1]),
                                          roundUp(z, local[2])};
  check(clEnqueueNDRangeKernel(ctx.queue(), k, 3, nullptr, global.data(), local.data(), 0, nullptr,
                               nullptr),
        "clEnqueueNDRangeKernel");
}

cl_mem makeBuffer(opencl::Context& ctx, cl_mem_flags flags, std::size_t bytes,
                  opencl::BufferHandle& into) {
  cl_int err = CL_SUCCESS;
  into = opencl::BufferHandle(
      clCreateBuffer(ctx.context(), flags, std::max<std::size_t>(bytes, 1), nullptr, &err));
  check(err, "clCreateBuffer");
  return into.get();
}

int slotOf(std::int64_t frame, int capacity) {
  return int(((frame % capacity) + capacity) % capacity);
}

}  // namespace

OpenClBackend::DeviceFrames& OpenClBackend::residentFrames(const saliency::FrameHistory& history,
                                                           std::int64_t first, std::int64_t last) {
  DeviceFrames& d = frames_;
  if (d.generation != history.generation() || d.capacity != history.capacity() ||
      d.width != history.width() || d.height != history.height() || d.color != history.hasColor()) {
    const bool realloc = d.capacity != history.capacity() || d.width != history.width() ||
                         d.height != history.height() || !d.depthM;
    d.generation = history.generation();
    d.capacity = history.capacity();
    d.width = history.width();
    d.height = history.height();
    d.color = history.hasColor();
    d.slotFrame.assign(std::size_t(d.capacity), std::numeric_limits<std::int64_t>::min());
    if (realloc) {
      const std::size_t px = std::size_t(d.capacity) * std::size_t(d.width) * std::size_t(d.height);
      makeBuffer(ctx_, CL_MEM_READ_ONLY, px * sizeof(std::uint16_t), d.intensity);
      makeBuffer(ctx_, CL_MEM_READ_ONLY, px * sizeof(std::uint16_t), d.depthCm);
      makeBuffer(ctx_, CL_MEM_READ_ONLY, px * sizeof(float), d.depthM);
    }
  }
  const std::size_t px = std::size_t(d.width) * std::size_t(d.height);
  for (std::int64_t t = first; t <= last; ++t) {
    const int slot = slotOf(t, d.capacity);
    if (d.slotFrame[std::size_t(slot)] == t) continue;
    const saliency::ChannelFrame& f = history.at(t);
    auto put = [&](cl_mem buffer, const void* data, std::size_t bytes) {
      check(clEnqueueWriteBuffer(ctx_.queue(), buffer, CL_FALSE, std::size_t(slot) * px * bytes,
                                 px * bytes, data, 0, nullptr, nullptr),
            "clEnqueueWriteBuffer");
    };
    if (d.color) put(d.intensity.get(), f.intensity.data(), sizeof(std::uint16_t));
    put(d.depthCm.get(), f.depthCm.data(), sizeof(std::uint16_t));
    put(d.depthM.get(), f.depthM.data(), sizeof(float));
    d.slotFrame[std::size_t(slot)] = t;
  }
  // The history's images stay alive and unchanged while the caller holds
  // it, but not necessarily after: wait for the copies before returning.
  check(clFinish(ctx_.queue()), "clFinish");
  return d;
}

OpenClBackend::OpenClBackend(const opencl::DeviceEntry& device) : ctx_(device) {}

std::string OpenClBackend::description() const {
  const auto& i = ctx_.info();
  return "OpenCL " + std::to_string(i.index) + ": " + i.label() + " (" + i.version + ", driver " +
         i.driverVersion + ")" +
         (ctx_.roundingAssumed() ? std::string(", correct fp32 divide/sqrt assumed by ") +
                                       opencl::kAssumeCorrectRoundingVariable + "=1"
                                 : std::string());
}

Image<std::int32_t> OpenClBackend::spatialSaliencyFilter(const saliency::SpatialFilterInput& in) {
  HostStaging staging(ctx_.queue());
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
  cl_kernel km = ctx_.kernel("spatial_filter", "spatial_filter_mask");
  setArgs(km, channel, depth, cw, ch, cstride, cl_float(in.window.nearM), cl_float(in.window.farM),
          radius, masked);
  enqueue2d(ctx_, km, stride + 2 * r, std::size_t(h));

  cl_kernel kx = ctx_.kernel("spatial_filter", "spatial_filter_x");
  setArgs(kx, masked, ch, cstride, taps, radius, rows);
  enqueue2d(ctx_, kx, stride / vw, std::size_t(h) + 2 * r);

  cl_kernel ky = ctx_.kernel("spatial_filter", "spatial_filter_y");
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

OpenClBackend::EnqueuedResponse OpenClBackend::enqueueResponse(const saliency::ResponseInput& in,
                                                               detail::HostStaging& staging) {
  const int w = in.region.width, h = in.region.height;
  const int rt = in.temporal.radius;
  DeviceFrames& ring = residentFrames(in.history, in.centreFrame - rt, in.centreFrame + rt);

  const std::size_t vw = ADHUC_SPATIAL_VECTOR_WIDTH;
  const std::size_t r = std::size_t(in.spatial.radius);
  const std::size_t stride = roundUp(std::size_t(w), vw);
  const std::size_t taps = std::size_t(2 * rt + 1);
  std::vector<cl_int>& slots = staging.stage<cl_int>(taps);
  std::vector<cl_float>& nearM = staging.stage<cl_float>(taps);
  std::vector<cl_float>& farM = staging.stage<cl_float>(taps);
  for (std::size_t i = 0; i < taps; ++i) {
    slots[i] = slotOf(in.centreFrame - rt + std::int64_t(i), ring.capacity);
    nearM[i] = in.windows[i].nearM;
    farM[i] = in.windows[i].farM;
  }
  cl_mem slotBuf = frameTable_.get(ctx_, taps * sizeof(cl_int));
  cl_mem nearBuf = nearTable_.get(ctx_, taps * sizeof(cl_float));
  cl_mem farBuf = farTable_.get(ctx_, taps * sizeof(cl_float));
  cl_mem evenBuf = evenTaps_.get(ctx_, taps * sizeof(cl_int));
  cl_mem oddBuf = oddTaps_.get(ctx_, taps * sizeof(cl_int));
  cl_mem spatialTaps = taps_.get(ctx_, in.spatial.q15.size() * sizeof(std::int32_t));
  const std::size_t pitch = roundUp(stride + 2 * r, vw);
  cl_mem planes = planes_.get(ctx_, 4 * pitch * std::size_t(h) * sizeof(cl_int));
  cl_mem rows = rows_.get(ctx_, 4 * stride * (std::size_t(h) + 2 * r) * sizeof(cl_int));
  cl_mem result = response_.get(ctx_, stride * std::size_t(h) * sizeof(cl_long));
  writeAll(ctx_, slotBuf, slots);
  writeAll(ctx_, nearBuf, nearM);
  writeAll(ctx_, farBuf, farM);
  writeAll(ctx_, evenBuf, in.temporal.even);
  writeAll(ctx_, oddBuf, in.temporal.odd);
  writeAll(ctx_, spatialTaps, in.spatial.q15);

  const cl_int useIntensity = in.alphaQ8 != ADHUC_ALPHA_ONE ? 1 : 0;
  const cl_int useDepth = in.alphaQ8 != 0 ? 1 : 0;
  const cl_int fw = ring.width, fpx = ring.width * ring.height, ntaps = cl_int(taps);
  const cl_int rx = in.region.x, ry = in.region.y, cw = w, ch = h, cstride = cl_int(stride),
               cpitch = cl_int(pitch), radius = in.spatial.radius, alpha = in.alphaQ8;
  // A depth-only ring has no intensity buffer content; bind the depth one.
  cl_mem intensity = ring.color ? ring.intensity.get() : ring.depthCm.get();
  cl_kernel kt = ctx_.kernel("saliency_response", "saliency_temporal");
  setArgs(kt, intensity, ring.depthCm.get(), ring.depthM.get(), fw, fpx, slotBuf, nearBuf, farBuf,
          evenBuf, oddBuf, ntaps, rx, ry, cw, ch, cpitch, radius, useIntensity, useDepth, planes);
  enqueue2d(ctx_, kt, pitch / vw, std::size_t(h));

  // The x pass only on the planes R uses.
  const cl_int firstPlane = useIntensity ? 0 : 2;
  const std::size_t planeCount = std::size_t(useIntensity + useDepth) * 2;
  cl_kernel kx = ctx_.kernel("saliency_response", "saliency_response_x");
  setArgs(kx, planes, ch, cstride, cpitch, spatialTaps, radius, firstPlane, rows);
  enqueue3d(ctx_, kx, stride / vw, std::size_t(h) + 2 * r, planeCount, {16, 16, 1});

  cl_kernel ky = ctx_.kernel("saliency_response", "saliency_response_y");
  setArgs(ky, rows, ch, cstride, spatialTaps, radius, alpha, result);
  enqueue2d(ctx_, ky, stride / vw, std::size_t(h));

  return {result, stride, &ring};
}

Image<std::int64_t> OpenClBackend::saliencyResponse(const saliency::ResponseInput& in) {
  HostStaging staging(ctx_.queue());
  in.validate();
  const int w = std::max(in.region.width, 0), h = std::max(in.region.height, 0);
  Image<std::int64_t> out(w, h);
  if (in.region.empty()) return out;
  readResponse(enqueueResponse(in, staging), out, CL_TRUE);
  return out;
}

void OpenClBackend::readResponse(const EnqueuedResponse& r, Image<std::int64_t>& out,
                                 cl_bool blocking) {
  const std::array<std::size_t, 3> origin{0, 0, 0};
  const std::array<std::size_t, 3> extent{std::size_t(out.width()) * sizeof(cl_long),
                                          std::size_t(out.height()), 1};
  check(clEnqueueReadBufferRect(ctx_.queue(), r.result, blocking, origin.data(), origin.data(),
                                extent.data(), r.stride * sizeof(cl_long), 0, extent[0], 0,
                                out.data(), 0, nullptr, nullptr),
        "clEnqueueReadBufferRect");
}

cl_mem OpenClBackend::enqueueMaxima(cl_mem response, int stride, cl_mem depth, int depthOffset,
                                    int depthStride, int width, int height,
                                    saliency::PassThroughWindow surface, std::int64_t threshold,
                                    int radius) {
  cl_mem flags = flags_.get(ctx_, std::size_t(width) * std::size_t(height));
  const cl_int cw = width, ch = height, cstride = stride, coffset = depthOffset,
               cdstride = depthStride, cradius = radius;
  const cl_long cthreshold = threshold;
  cl_kernel k = ctx_.kernel("local_maxima", "local_maxima");
  setArgs(k, response, cstride, depth, coffset, cdstride, cw, ch, cl_float(surface.nearM),
          cl_float(surface.farM), cthreshold, cradius, flags);
  enqueue2d(ctx_, k, std::size_t(width), std::size_t(height));
  return flags;
}

Image<std::uint8_t> OpenClBackend::localMaxima(const saliency::LocalMaximaInput& in) {
  HostStaging staging(ctx_.queue());
  in.validate();
  const int w = in.response.width(), h = in.response.height();
  Image<std::uint8_t> out(w, h);
  if (out.empty()) return out;
  const std::size_t px = std::size_t(w) * std::size_t(h);
  cl_mem response = response_.get(ctx_, px * sizeof(cl_long));
  cl_mem depth = depth_.get(ctx_, px * sizeof(float));
  check(clEnqueueWriteBuffer(ctx_.queue(), response, CL_FALSE, 0, px * sizeof(cl_long),
                             in.response.data(), 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
  writeRegion(ctx_, depth, in.depth, in.region);
  cl_mem flags = enqueueMaxima(response, w, depth, 0, w, w, h, in.surface, in.threshold, in.radius);
  check(clEnqueueReadBuffer(ctx_.queue(), flags, CL_TRUE, 0, px, out.data(), 0, nullptr, nullptr),
        "clEnqueueReadBuffer");
  return out;
}

// R stays in its device buffer and the depth in the ring: the local-maxima
// kernel reads both there (no read-back and re-upload of R, no upload of
// the region's depth), and one wait reads both results.
Backend::ResponseMaxima OpenClBackend::responseAndMaxima(const saliency::ResponseInput& in,
                                                         saliency::PassThroughWindow surface,
                                                         std::int64_t threshold, int radius) {
  HostStaging staging(ctx_.queue());
  in.validate();
  const int w = std::max(in.region.width, 0), h = std::max(in.region.height, 0);
  ResponseMaxima out{Image<std::int64_t>(w, h), Image<std::uint8_t>(w, h)};
  // The maxima's own checks, on what R will be.
  saliency::LocalMaximaInput{
      out.response, in.history.at(in.centreFrame).depthM, in.region, surface, threshold, radius}
      .validate();
  if (in.region.empty()) return out;
  const EnqueuedResponse r = enqueueResponse(in, staging);
  const DeviceFrames& ring = *r.ring;
  const int slot = slotOf(in.centreFrame, ring.capacity);
  const int depthOffset = slot * ring.width * ring.height + in.region.y * ring.width + in.region.x;
  cl_mem flags = enqueueMaxima(r.result, int(r.stride), ring.depthM.get(), depthOffset, ring.width,
                               w, h, surface, threshold, radius);
  readResponse(r, out.response, CL_FALSE);  // complete once the blocking read below returns
  check(clEnqueueReadBuffer(ctx_.queue(), flags, CL_TRUE, 0, std::size_t(w) * std::size_t(h),
                            out.maxima.data(), 0, nullptr, nullptr),
        "clEnqueueReadBuffer");
  return out;
}

Image<std::int64_t> OpenClBackend::hog3dBinning(const description::Hog3dInput& in) {
  HostStaging staging(ctx_.queue());
  in.validate();
  Image<std::int64_t> out(ADHUC_HOG3D_ROW_VALUES, int(in.supports.size()));
  if (in.supports.empty()) return out;
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
  std::int64_t last = std::numeric_limits<std::int64_t>::min();
  for (const auto& s : in.supports) {
    first = std::min(first, s.firstFrame - 1);
    last = std::max(last, s.firstFrame + s.frames);
  }
  DeviceFrames& ring = residentFrames(in.history, first, last);

  std::vector<cl_int>& table = staging.stage<cl_int>(8 * in.supports.size(), 0);
  for (std::size_t i = 0; i < in.supports.size(); ++i) {
    const auto& s = in.supports[i];
    cl_int* e = &table[8 * i];
    e[0] = slotOf(s.firstFrame - 1, ring.capacity);
    e[1] = s.frames;
    e[2] = s.x;
    e[3] = s.y;
    e[4] = s.side;
    e[5] = std::bit_cast<cl_int>(s.window.nearM);
    e[6] = std::bit_cast<cl_int>(s.window.farM);
  }
  std::vector<cl_int>& normals = staging.stage<cl_int>(0);
  for (const auto& n : description::icosahedronNormalsQ10())
    normals.insert(normals.end(), n.begin(), n.end());
  cl_mem supports = supports_.get(ctx_, table.size() * sizeof(cl_int));
  cl_mem normalBuf = normals_.get(ctx_, normals.size() * sizeof(cl_int));
  cl_mem bins = bins_.get(ctx_, out.sizeBytes());
  writeAll(ctx_, supports, table);
  writeAll(ctx_, normalBuf, normals);

  const cl_int fw = ring.width, fh = ring.height, cap = ring.capacity,
               count = cl_int(in.supports.size()), threshold = description::neighbourThresholdQ10(),
               color = ring.color ? 1 : 0;
  cl_mem intensity = ring.color ? ring.intensity.get() : ring.depthCm.get();
  cl_kernel k = ctx_.kernel("hog3d_binning", "hog3d_binning");
  setArgs(k, intensity, ring.depthCm.get(), ring.depthM.get(), fw, fh, cap, supports, count,
          normalBuf, threshold, color, bins);
  enqueue3d(ctx_, k, ADHUC_HOG3D_BANDS, in.supports.size(), 2, {ADHUC_HOG3D_BANDS, 1, 1});
  check(clEnqueueReadBuffer(ctx_.queue(), bins, CL_TRUE, 0, out.sizeBytes(), out.data(), 0, nullptr,
                            nullptr),
        "clEnqueueReadBuffer");
  return out;
}

Image<std::int64_t> OpenClBackend::nearestWord(const recognition::NearestWordInput& in) {
  HostStaging staging(ctx_.queue());
  in.validate();
  const int rows = in.descriptors.rows(), dims = in.descriptors.dims(), k = in.words.rows();
  Image<std::int64_t> out(2, rows);
  if (rows == 0) return out;
  if (descriptorGeneration_ != in.descriptors.generation() || !descriptors_) {
    const auto& v = in.descriptors.values();  // row-major, as the kernel reads it
    makeBuffer(ctx_, CL_MEM_READ_ONLY, v.size() * sizeof(std::uint16_t), descriptors_);
    check(clEnqueueWriteBuffer(ctx_.queue(), descriptors_.get(), CL_TRUE, 0,
                               v.size() * sizeof(std::uint16_t), v.data(), 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
    descriptorGeneration_ = in.descriptors.generation();
  }
  const int padded = int(roundUp(std::size_t(k), ADHUC_WORD_BLOCK));
  cl_mem words = words_.get(ctx_, std::size_t(padded) * std::size_t(dims) * sizeof(std::uint16_t));
  cl_mem wordNorms = wordNorms_.get(ctx_, std::size_t(padded) * sizeof(cl_int));
  cl_mem firstWord = firstWord_.get(ctx_, std::size_t(dims) * sizeof(std::uint16_t));
  // The codebook is transposed and uploaded once per generation (a frame's
  // encoding asks the same 1000 words every time; k-means, new ones per
  // iteration).
  // (A larger codebook reallocates the buffers; it is also a new generation.)
  if (wordsGeneration_ != in.words.generation()) {
    std::vector<std::uint16_t>& w =
        staging.stage<std::uint16_t>(std::size_t(padded) * std::size_t(dims), 0);
    std::vector<cl_int>& norms = staging.stage<cl_int>(std::size_t(padded), 0);
    for (int j = 0; j < k; ++j) {
      const auto r = in.words.row(j);
      cl_int n = 0;
      for (int d = 0; d < dims; ++d) {
        w[std::size_t(d) * std::size_t(padded) + std::size_t(j)] = r[std::size_t(d)];
        n += cl_int(r[std::size_t(d)]) * cl_int(r[std::size_t(d)]);
      }
      norms[std::size_t(j)] = n;
    }
    writeAll(ctx_, words, w);
    writeAll(ctx_, wordNorms, norms);
    check(clEnqueueWriteBuffer(ctx_.queue(), firstWord, CL_TRUE, 0,
                               std::size_t(dims) * sizeof(std::uint16_t), in.words.row(0).data(), 0,
                               nullptr, nullptr),
          "clEnqueueWriteBuffer");
    wordsGeneration_ = in.words.generation();
  }
  // A work-item per ADHUC_WORD_ROWS (4) descriptors. Few
  // (one frame's): split the words into chunks so that about 16 work-groups
  // run; many (k-means): one chunk, one pass.
  const int blocks = padded / ADHUC_WORD_BLOCK;
  const std::size_t items = (std::size_t(rows) + ADHUC_WORD_ROWS - 1) / ADHUC_WORD_ROWS;
  const int groups = int(roundUp(items, 64) / 64);
  const int chunks = std::clamp(16 / groups, 1, blocks);
  const int chunkWords = ((blocks + chunks - 1) / chunks) * ADHUC_WORD_BLOCK;
  const int used = (blocks * ADHUC_WORD_BLOCK + chunkWords - 1) / chunkWords;
  Image<std::int64_t> partial(2 * used, rows);
  cl_mem result = nearest_.get(ctx_, partial.sizeBytes());
  const cl_int crows = rows, cdims = dims, ck = k, cpadded = padded, cchunk = chunkWords;
  cl_kernel kn = ctx_.kernel("nearest_word", "nearest_word");
  setArgs(kn, descriptors_.get(), crows, cdims, words, firstWord, wordNorms, ck, cpadded, cchunk,
          result);
  enqueue3d(ctx_, kn, items, std::size_t(used), 1, {64, 1, 1});
  check(clEnqueueReadBuffer(ctx_.queue(), result, CL_TRUE, 0, partial.sizeBytes(), partial.data(),
                            0, nullptr, nullptr),
        "clEnqueueReadBuffer");
  for (int i = 0; i < rows; ++i) {
    int best = 0;  // chunk order, strictly smaller: the lowest word index on ties
    for (int c = 1; c < used; ++c)
      if (partial.at(2 * c + 1, i) < partial.at(2 * best + 1, i)) best = c;
    out.at(0, i) = partial.at(2 * best, i);
    out.at(1, i) = partial.at(2 * best + 1, i);
  }
  return out;
}

Image<float> OpenClBackend::chiSquaredDistances(const recognition::ChiSquaredInput& in) {
  HostStaging staging(ctx_.queue());
  in.validate();
  Image<float> out(in.b.height(), in.a.height());
  if (out.empty()) return out;
  cl_mem a = histA_.get(ctx_, in.a.sizeBytes());
  cl_mem b = histB_.get(ctx_, in.b.sizeBytes());
  cl_mem result = distances_.get(ctx_, out.sizeBytes());
  check(clEnqueueWriteBuffer(ctx_.queue(), a, CL_FALSE, 0, in.a.sizeBytes(), in.a.data(), 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");
  check(clEnqueueWriteBuffer(ctx_.queue(), b, CL_FALSE, 0, in.b.sizeBytes(), in.b.data(), 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");
  const cl_int ar = in.a.height(), br = in.b.height(), bins = in.a.width();
  cl_kernel k = ctx_.kernel("chi_squared", "chi_squared");
  setArgs(k, a, ar, b, br, bins, result);
  // A work-item per row of a and ADHUC_CHI_ROWS (8) rows of b; work-groups
  // of 8 such items: a frame's 3 x 268 pairs make 15 groups, about 8 for
  // each core of a 2-core CPU.
  enqueue3d(ctx_, k, (std::size_t(br) + ADHUC_CHI_ROWS - 1) / ADHUC_CHI_ROWS, std::size_t(ar), 1,
            {8, 1, 1});
  check(clEnqueueReadBuffer(ctx_.queue(), result, CL_TRUE, 0, out.sizeBytes(), out.data(), 0,
                            nullptr, nullptr),
        "clEnqueueReadBuffer");
  return out;
}

}  // namespace adhuc
