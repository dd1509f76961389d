// Localization plus tracking per frame (issue 4's target: at most 10 ms per
// 640x480 frame with 3 people on one core, median). Frames: 90 consecutive
// frames of the simulator's paper preset with 3 players, rendered before
// timing; at the end of the stretch the localizer and tracker start afresh.
// Run: build/bin/adhuc_bench_localization --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <vector>

#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/sources/simulator.hpp"
#include "adhuc/tracking/tracker.hpp"

namespace {

const std::vector<adhuc::RgbdFrame>& frames() {
  static const std::vector<adhuc::RgbdFrame> fs = [] {
    auto cfg = adhuc::sim::SimConfig::preset("paper");
    cfg.players = 3;
    cfg.rounds = 1;
    adhuc::sim::SceneSimulator s(cfg, 7);
    std::vector<adhuc::RgbdFrame> out;
    while (auto f = s.next()) {
      if (f->index < 30) continue;  // the players are in place
      out.push_back(std::move(*f));
      if (out.size() == 90) break;
    }
    return out;
  }();
  return fs;
}

template <typename Make>
void run(benchmark::State& state, Make make, bool track,
         adhuc::tracking::Tracker::Parameters tp = {}) {
  const auto& fs = frames();  // rendered before timing
  auto loc = make();
  adhuc::tracking::Tracker tracker(tp);
  std::size_t i = 0, people = 0, reported = 0;
  for (auto _ : state) {
    if (i % fs.size() == 0) {
      state.PauseTiming();
      loc = make();
      tracker.reset();
      state.ResumeTiming();
    }
    const auto& f = fs[i++ % fs.size()];
    const auto r = loc.localize(f);
    people += r.people.size();
    if (track) {
      const auto regions = tracker.update(f, r);
      reported += regions.size();
      benchmark::DoNotOptimize(regions.data());
    }
    benchmark::DoNotOptimize(r.people.data());
  }
  state.SetItemsProcessed(state.iterations());  // items = frames
  state.counters["candidates_per_frame"] = double(people) / double(state.iterations());
  if (track) state.counters["reported_per_frame"] = double(reported) / double(state.iterations());
}

using adhuc::localization::Localizer;

void BM_LocalizeAndTrack(benchmark::State& state) {
  run(
      state, [] { return Localizer(); }, true);
}

// The same without the person-aware cut at the body's depth
// (Localizer::Parameters::bodyDepthM = 0), for what that cut costs.
void BM_LocalizeAndTrack_NoBodyDepthCut(benchmark::State& state) {
  Localizer::Parameters p;
  p.bodyDepthM = 0;
  run(
      state, [p] { return Localizer(p); }, true);
}

// The same without the person-aware merge of a body's parts
// (Localizer::Parameters::lastPersonMergeM = 0), for what that merge costs.
void BM_LocalizeAndTrack_NoLastPersonMerge(benchmark::State& state) {
  Localizer::Parameters p;
  p.lastPersonMergeM = 0;
  run(
      state, [p] { return Localizer(p); }, true);
}

// The same without the cut of a sudden join
// (Localizer::Parameters::suddenGrowthFactor = 0), for what that cut costs.
void BM_LocalizeAndTrack_NoSuddenGrowthCut(benchmark::State& state) {
  Localizer::Parameters p;
  p.suddenGrowthFactor = 0;
  run(
      state, [p] { return Localizer(p); }, true);
}

// The same without the tracker's hidden birth
// (Tracker::Parameters::hiddenBirthDepthM = 0), for what that rule costs.
void BM_LocalizeAndTrack_NoHiddenBirth(benchmark::State& state) {
  adhuc::tracking::Tracker::Parameters tp;
  tp.hiddenBirthDepthM = 0;
  run(
      state, [] { return Localizer(); }, true, tp);
}

// The same without the birth margin
// (Tracker::Parameters::birthHogMargin = 0), for what that rule costs.
void BM_LocalizeAndTrack_NoBirthMargin(benchmark::State& state) {
  adhuc::tracking::Tracker::Parameters tp;
  tp.birthHogMargin = 0;
  run(
      state, [] { return Localizer(); }, true, tp);
}

void BM_LocalizeOnly(benchmark::State& state) {
  run(
      state, [] { return Localizer(); }, false);
}

// The sliding-window baseline (800 windows), for the ratio.
void BM_BaselineHogSlidingWindows(benchmark::State& state) {
  run(
      state, [] { return adhuc::localization::BaselineLocalizer(); }, false);
}

}  // namespace

// One thread, wall and CPU time: the target is per core.
BENCHMARK(BM_LocalizeAndTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeAndTrack_NoBodyDepthCut)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeAndTrack_NoLastPersonMerge)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeAndTrack_NoSuddenGrowthCut)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeAndTrack_NoHiddenBirth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeAndTrack_NoBirthMargin)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalizeOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineHogSlidingWindows)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
