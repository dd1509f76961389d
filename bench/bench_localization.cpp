// Localization per frame (issue 4's target: at most 10 ms per 640x480 frame
// with 3 people on one core). Frames: the simulator's paper preset, 3 players,
// rendered once before timing. Run: build/bin/adhuc_bench_localization
#include <benchmark/benchmark.h>

#include <vector>

#include "adhuc/localization/localizer.hpp"
#include "adhuc/sources/simulator.hpp"

namespace {

const std::vector<adhuc::RgbdFrame>& frames() {
  static const std::vector<adhuc::RgbdFrame> fs = [] {
    auto cfg = adhuc::sim::SimConfig::preset("paper");
    cfg.players = 3;
    cfg.rounds = 1;
    adhuc::sim::SceneSimulator s(cfg, 7);
    std::vector<adhuc::RgbdFrame> out;
    int n = 0;
    while (auto f = s.next())
      if (n++ % 10 == 0) out.push_back(std::move(*f));
    return out;
  }();
  return fs;
}

void BM_LocalizeFrame(benchmark::State& state) {
  const auto& fs = frames();  // rendered before timing
  adhuc::localization::Localizer loc;
  std::size_t i = 0, people = 0;
  for (auto _ : state) {
    const auto r = loc.localize(fs[i++ % fs.size()]);
    people += r.people.size();
    benchmark::DoNotOptimize(r.people.data());
  }
  state.SetItemsProcessed(state.iterations());  // items = frames
  state.counters["accepted_per_frame"] = double(people) / double(state.iterations());
}

}  // namespace

// One thread, CPU time: the target is per core.
BENCHMARK(BM_LocalizeFrame)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
