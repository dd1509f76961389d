#pragma once
// The backend contract: one interface, two implementations that agree byte for
// byte. The CPU reference is plain scalar C++ and defines the right answer;
// the OpenCL backend runs kernels/*.cl.
//
// Threads: a Backend is used by one thread at a time (its buffers and, for
// OpenCL, its command queue are its own). Several Backends may run at once
// in one process, on the same OpenCL device or not: each OpenCL Backend has
// its own context, queue and compiled programs, and the OpenCL driver
// shares the device between them. So one camera's Pipeline gets its own
// Backend (docs/library.md); tests/test_pipeline.cpp runs four at once.
#include <functional>
#include <memory>
#include <string>

#include "adhuc/description/hog3d.hpp"
#include "adhuc/device.hpp"
#include "adhuc/image.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/saliency/local_maxima.hpp"
#include "adhuc/saliency/saliency_response.hpp"
#include "adhuc/saliency/spatial_filter.hpp"

namespace adhuc {

enum class BackendKind { CpuReference, OpenCl };

class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendKind kind() const noexcept = 0;
  // What actually runs, for logs and reports: "CPU reference (scalar C++)" or
  // "OpenCL 0: <platform> / <device> (<version>)". After an automatic choice
  // that found no device it also says why.
  virtual std::string description() const = 0;

  // eq. (1)-(3): pass-through mask times separable Gaussian over the region.
  // Output: region-sized Q8 image (kernel_abi.h). Throws InvalidArgument.
  virtual Image<std::int32_t> spatialSaliencyFilter(const saliency::SpatialFilterInput& input) = 0;

  // eq. (1)-(6): the saliency response R over one affiliation region.
  // Region-sized int64 (kernel_abi.h). Throws InvalidArgument.
  virtual Image<std::int64_t> saliencyResponse(const saliency::ResponseInput& input) = 0;

  // Sec. 3: 1 at each local maximum of R on the person's surface, else 0.
  virtual Image<std::uint8_t> localMaxima(const saliency::LocalMaximaInput& input) = 0;
  // The two above in one call, as the features stage makes them: R over the
  // region, then its local maxima with the depth of R's centre frame. The
  // same images as saliencyResponse(response) and localMaxima over it; the
  // OpenCL backend keeps R and the depth on the device between the two.
  struct ResponseMaxima {
    Image<std::int64_t> response;
    Image<std::uint8_t> maxima;
  };
  virtual ResponseMaxima responseAndMaxima(const saliency::ResponseInput& response,
                                           saliency::PassThroughWindow surface,
                                           std::int64_t threshold, int radius);

  // Sec. 4: HOG3D votes and gradient counts, one row per support region.
  virtual Image<std::int64_t> hog3dBinning(const description::Hog3dInput& input) = 0;

  // Sec. 5: per descriptor, (nearest word, squared distance).
  virtual Image<std::int64_t> nearestWord(const recognition::NearestWordInput& input) = 0;

  // Sec. 5: chi-squared distances, M x N.
  virtual Image<float> chiSquaredDistances(const recognition::ChiSquaredInput& input) = 0;
};

// The backend the selection names. Cpu and Auto never fail; OpenCl throws
// DeviceNotFound (naming the devices that exist) or OpenClError.
// With selection.onDeviceError == UseCpu an OpenCL backend is wrapped so that
// a device failure mid-run moves it to the CPU reference; `onFallback` hears
// about it (default: one line on stderr).
std::unique_ptr<Backend> makeBackend(
    const DeviceSelection& selection,
    const std::function<void(const std::string&)>& onFallback = {});
std::unique_ptr<Backend> makeCpuReferenceBackend();

}  // namespace adhuc
