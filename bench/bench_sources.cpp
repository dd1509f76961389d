// Frame sources: the simulator streamed (the target is 30 frames/s
// of 640x480 RGB-D on this 2-core machine). Run: build/bin/adhuc_bench_sources
#include <benchmark/benchmark.h>

#include "adhuc/sources/simulator.hpp"

namespace {

void BM_SimulatorFrame(benchmark::State& state, const char* preset) {
  auto config = adhuc::sim::SimConfig::preset(preset);
  config.rounds = 60;  // long enough never to run out
  adhuc::sim::SceneSimulator sim(config, 1);
  for (auto _ : state) {
    auto f = sim.next();
    if (!f) {
      state.SkipWithError("scene ended");
      break;
    }
    benchmark::DoNotOptimize(f->depthM.data());
  }
  state.SetItemsProcessed(state.iterations());  // items = frames
  state.counters["frames_per_second"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_SimulatorFrame, easy, "easy")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatorFrame, paper, "paper")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatorFrame, hard, "hard")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
