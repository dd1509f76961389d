// Throughput of the spatial saliency filter (eq. 1-3) on both backends at
// 640x480, beside a plain memory copy of the same traffic measured in the same
// run: the physical limit for a kernel that must read and write that much.
// Each backend's result is checked against the reference before it is timed.
// Run: build/bin/adhuc_bench_kernels  (docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <cstring>
#include <memory>
#include <vector>

#include "adhuc/backend.hpp"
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
    backend = adhuc::makeBackend(adhuc::DeviceSelection::parse(device));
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
BENCHMARK_MAIN();
