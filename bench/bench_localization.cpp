// Localization plus tracking per frame (issue 4's target: at most 10 ms per
// 640x480 frame with 3 people on one core, median). Frames: 90 consecutive
// frames of the simulator's paper preset with 3 players, rendered before
// timing. Every run of a benchmark is exactly one pass over the stretch
// (kStretchIterations), the localizer and tracker new at its start: a
// run's mean time and its counters are then those of the 90 frames, the
// same in every repetition. (Before, a run took as many frames as its
// minimum time allowed and wrapped round mid-stretch at a different frame
// per variant, so the first frames counted twice and the counters of two
// variants differed where their work did not: docs/benchmarks.md.)
// Run: build/bin/adhuc_bench_localization --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <string>
#include <vector>

#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/sources/simulator.hpp"
#include "adhuc/tracking/tracker.hpp"

namespace {

constexpr int kStretchIterations = 90;  // one iteration a frame: the whole stretch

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
      if (out.size() == std::size_t(kStretchIterations)) break;
    }
    return out;
  }();
  return fs;
}

template <typename Make>
void run(benchmark::State& state, Make make, bool track,
         adhuc::tracking::Tracker::Parameters tp = {}) {
  const auto& fs = frames();  // rendered before timing
  if (fs.size() != std::size_t(kStretchIterations)) {
    state.SkipWithError("the simulator gave fewer frames than the stretch");
    return;
  }
  auto loc = make();
  adhuc::tracking::Tracker tracker(tp);
  std::size_t i = 0, people = 0, reported = 0;
  std::array<double, adhuc::localization::kStageNames.size()> stageMs{};
  double trackMs = 0;
  for (auto _ : state) {
    if (i == fs.size()) {  // only if the fixed count were overridden
      state.SkipWithError("more iterations than the stretch's frames");
      break;
    }
    const auto& f = fs[i++];
    const auto r = loc.localize(f);
    people += r.people.size();
    for (std::size_t k = 0; k < stageMs.size(); ++k) stageMs[k] += r.stageMs[k];
    if (track) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto regions = tracker.update(f, r);
      trackMs +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      reported += regions.size();
      benchmark::DoNotOptimize(regions.data());
    }
    benchmark::DoNotOptimize(r.people.data());
  }
  state.SetItemsProcessed(state.iterations());  // items = frames
  state.counters["candidates_per_frame"] = double(people) / double(state.iterations());
  if (track) state.counters["reported_per_frame"] = double(reported) / double(state.iterations());
  // Where a frame's time goes: each localizer stage's own clock
  // (LocalizationResult::stageMs) and the tracker's, milliseconds a frame.
  const double n = double(state.iterations());
  for (std::size_t k = 0; k < stageMs.size(); ++k)
    state.counters[std::string(adhuc::localization::kStageNames[k]) + "_ms"] = stageMs[k] / n;
  if (track) state.counters["track_ms"] = trackMs / n;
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

// One thread, wall and CPU time: the target is per core. A fixed
// iteration count (one pass) overrides --benchmark_min_time; use
// --benchmark_repetitions for more samples.
#define ADHUC_STRETCH(name) \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)->Iterations(kStretchIterations)
ADHUC_STRETCH(BM_LocalizeAndTrack);
ADHUC_STRETCH(BM_LocalizeAndTrack_NoBodyDepthCut);
ADHUC_STRETCH(BM_LocalizeAndTrack_NoLastPersonMerge);
ADHUC_STRETCH(BM_LocalizeAndTrack_NoSuddenGrowthCut);
ADHUC_STRETCH(BM_LocalizeAndTrack_NoHiddenBirth);
ADHUC_STRETCH(BM_LocalizeAndTrack_NoBirthMargin);
ADHUC_STRETCH(BM_LocalizeOnly);
ADHUC_STRETCH(BM_BaselineHogSlidingWindows);
BENCHMARK_MAIN();
