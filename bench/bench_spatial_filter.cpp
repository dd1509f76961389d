// Throughput of the spatial saliency filter (eq. 1-3) on both backends at
// 640x480, beside a plain memory copy of the same traffic measured in the same
// run: the physical limit for a kernel that must read and write that much.
// Each backend's result is checked against the reference before it is timed.
// Beside them, OpenCV's GaussianBlur on the same region (CPU and UMat).
// Run: build/bin/adhuc_bench_kernels  (docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "adhuc/backend.hpp"
#include "bench_device.hpp"
#include "conformance/compare.hpp"
#include "saliency/spatial_filter_op.hpp"

namespace {

using adhuc::Rect;
using adhuc::saliency::SpatialFilterOp;

// Two shapes: the whole 640x480 frame, and one person's affiliation region
// (a 1.7 m adult at 2.5 m is about 190 x 360 px with f = 525 px).
struct Shape {
  Rect region;
  const char* name;
};
constexpr Shape kShapes[] = {{{0, 0, 640, 480}, "frame 640x480"},
                             {{220, 60, 190, 360}, "person region 190x360"}};

const SpatialFilterOp::Problem& problem(int shape) {
  static const SpatialFilterOp::Problem problems[] = {
      SpatialFilterOp::makeProblem(640, 480, kShapes[0].region, 5.0, 42),
      SpatialFilterOp::makeProblem(640, 480, kShapes[1].region, 5.0, 43)};
  return problems[shape];
}

const SpatialFilterOp::Output& referenceOutput(int shape) {
  static const SpatialFilterOp::Output outputs[] = {SpatialFilterOp::runReference(problem(0)),
                                                    SpatialFilterOp::runReference(problem(1))};
  return outputs[shape];
}

void setCounters(benchmark::State& state, const SpatialFilterOp::Problem& p) {
  state.SetItemsProcessed(state.iterations() * p.region.area());  // items = pixels
  state.SetBytesProcessed(state.iterations() * std::int64_t(SpatialFilterOp::bytesMoved(p)));
  state.counters["multiply_adds"] = benchmark::Counter(
      double(state.iterations()) * SpatialFilterOp::operations(p), benchmark::Counter::kIsRate);
}

void runBackend(benchmark::State& state, const char* device) {
  std::unique_ptr<adhuc::Backend> backend;
  try {
    backend = adhuc::makeBackend(adhuc::bench::deviceFor(device));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const int shape = int(state.range(0));
  const auto& p = problem(shape);
  if (auto diff = adhuc::conformance::firstDifference(referenceOutput(shape),
                                                      SpatialFilterOp::runOn(*backend, p))) {
    state.SkipWithError(("result differs from the reference: " + *diff).c_str());
    return;
  }
  state.SetLabel(std::string(kShapes[shape].name) + ", " + backend->description());
  for (auto _ : state) {
    auto out = SpatialFilterOp::runOn(*backend, p);
    benchmark::DoNotOptimize(out.data());
  }
  setCounters(state, p);
}

void BM_SpatialFilter_CpuReference(benchmark::State& state) { runBackend(state, "cpu"); }
void BM_SpatialFilter_OpenCl(benchmark::State& state) { runBackend(state, "opencl"); }

// The same bytes the filter must move (10 B per pixel: read 6, write 4) as a
// memcpy of 5 B per pixel (read 5, write 5).
void BM_MemoryCopy_SameTraffic(benchmark::State& state) {
  const int shape = int(state.range(0));
  const std::size_t bytes = std::size_t(SpatialFilterOp::bytesMoved(problem(shape)) / 2);
  std::vector<unsigned char> src(bytes, 1), dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * problem(shape).region.area());
  state.SetBytesProcessed(state.iterations() * std::int64_t(2 * bytes));
  state.SetLabel(kShapes[shape].name);
}

// What a user would pick instead: OpenCV's GaussianBlur with the same sigma
// on the same region of a float frame (the filter's eq. 1 without the
// pass-through), on the CPU (OpenCV's own threads, cv::getNumThreads()) and
// through its OpenCL path (cv::UMat: upload, blur, download, as the engine's
// call does). Not the same operation byte for byte: the comparison users make.
cv::Mat floatFrame() {
  cv::Mat m(480, 640, CV_32F);
  cv::randu(m, 0.0f, 4.0f);
  return m;
}

cv::Rect cvRegion(int shape) {
  const Rect& r = kShapes[shape].region;
  return {r.x, r.y, r.width, r.height};
}

void openCvCounters(benchmark::State& state, int shape, const char* path) {
  state.SetItemsProcessed(state.iterations() * kShapes[shape].region.area());
  state.SetLabel(std::string(kShapes[shape].name) + ", OpenCV " + CV_VERSION + " " + path +
                 ", sigma 5");
}

void BM_OpenCvGaussianBlur_Cpu(benchmark::State& state) {
  const int shape = int(state.range(0));
  const cv::Mat frame = floatFrame();
  cv::Mat out;
  for (auto _ : state) {
    cv::GaussianBlur(frame(cvRegion(shape)), out, cv::Size(0, 0), 5.0, 5.0, cv::BORDER_REPLICATE);
    benchmark::DoNotOptimize(out.data);
  }
  openCvCounters(state, shape, ("CPU, " + std::to_string(cv::getNumThreads()) + " threads").c_str());
}

void BM_OpenCvGaussianBlur_OpenCl(benchmark::State& state) {
  const int shape = int(state.range(0));
  const cv::Mat frame = floatFrame();
  cv::Mat back;
  for (auto _ : state) {
    cv::UMat in, out;
    frame(cvRegion(shape)).copyTo(in);
    cv::GaussianBlur(in, out, cv::Size(0, 0), 5.0, 5.0, cv::BORDER_REPLICATE);
    out.copyTo(back);
    benchmark::DoNotOptimize(back.data);
  }
  openCvCounters(state, shape, ("OpenCL (UMat) on " + cv::ocl::Device::getDefault().name()).c_str());
}

}  // namespace

// Argument: 0 = whole frame, 1 = person region. Wall time throughout: PoCL
// runs the kernels on its own threads.
BENCHMARK(BM_MemoryCopy_SameTraffic)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_SpatialFilter_CpuReference)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SpatialFilter_OpenCl)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvGaussianBlur_Cpu)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// OpenCV's OpenCL row only where OpenCV finds an OpenCL device (said on
// stderr otherwise): a missing optional path is not a failed self-check.
int main(int argc, char** argv) {
  cv::ocl::setUseOpenCL(true);
  if (cv::ocl::haveOpenCL() && cv::ocl::useOpenCL())
    benchmark::RegisterBenchmark("BM_OpenCvGaussianBlur_OpenCl", BM_OpenCvGaussianBlur_OpenCl)
        ->Arg(0)
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  else
    std::fprintf(stderr, "adhuc_bench_kernels: OpenCV sees no OpenCL device, no UMat rows (OpenCV looks for GPUs by default: OPENCV_OPENCL_DEVICE=:CPU: lets it use PoCL)\n");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
