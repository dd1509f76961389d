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

using adhuc::saliency::SpatialFilterOp;

const SpatialFilterOp::Problem& frameProblem() {
  static const auto p = SpatialFilterOp::makeProblem(640, 480, {0, 0, 640, 480}, 5.0, 42);
  return p;
}

const SpatialFilterOp::Output& referenceOutput() {
  static const auto out = SpatialFilterOp::runReference(frameProblem());
  return out;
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
  const auto& p = frameProblem();
  if (auto diff = adhuc::conformance::firstDifference(referenceOutput(),
                                                      SpatialFilterOp::runOn(*backend, p))) {
    state.SkipWithError(("result differs from the reference: " + *diff).c_str());
    return;
  }
  state.SetLabel(backend->description());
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
  const std::size_t bytes = std::size_t(SpatialFilterOp::bytesMoved(frameProblem()) / 2);
  std::vector<unsigned char> src(bytes, 1), dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * frameProblem().region.area());
  state.SetBytesProcessed(state.iterations() * std::int64_t(2 * bytes));
}

}  // namespace

BENCHMARK(BM_MemoryCopy_SameTraffic)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_SpatialFilter_CpuReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SpatialFilter_OpenCl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
