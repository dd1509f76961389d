// Frame sources: the simulator streamed (the target is 30 frames/s
// of 640x480 RGB-D on this 2-core machine), and .oni recordings read by the
// engine's reader (OniFileSource; OpenNI2's player paces them at 30 frames/s
// by design), and ROS bags read through bag: (BagSource; the target is 10x
// real time for 640x480 depth and color). Run: build/bin/adhuc_bench_sources
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>

#include "adhuc/sources/openni2.hpp"
#include "adhuc/sources/rosbag.hpp"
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

// A recording written once per process by `write` into a temporary file
// named after `key`, removed at exit.
template <class Write>
std::filesystem::path cachedRecording(const std::string& key, Write write) {
  static std::map<std::string, std::filesystem::path> files;
  auto& f = files[key];
  if (f.empty()) {
    f = std::filesystem::temp_directory_path() / ("adhuc_bench_" + std::to_string(::getpid()) + "_" + key);
    write(f);
    static const auto cleanup = [] {
      std::atexit([] {
        for (const auto& [k, p] : files) std::filesystem::remove(p);
      });
      return 0;
    }();
    (void)cleanup;
  }
  return f;
}

// 60 simulated 640x480 frames with color, written once per depth codec.
std::filesystem::path recording(adhuc::openni2::DepthCodec codec) {
  return cachedRecording(std::to_string(int(codec)) + ".oni", [&](const std::filesystem::path& f) {
    adhuc::sim::SceneSimulator sim(adhuc::sim::SimConfig::preset("paper"), 1);
    adhuc::openni2::OniWriter w(f, sim.camera(), true, codec);
    for (int i = 0; i < 60; ++i) w.write(*sim.next());
    w.close();
  });
}

void BM_OniFileFrame(benchmark::State& state, adhuc::openni2::DepthCodec codec) {
  const auto file = recording(codec);
  auto src = std::make_unique<adhuc::openni2::OniFileSource>(file);
  for (auto _ : state) {
    auto f = src->next();
    if (!f) {
      state.PauseTiming();
      src = std::make_unique<adhuc::openni2::OniFileSource>(file);
      state.ResumeTiming();
      f = src->next();
    }
    benchmark::DoNotOptimize(f->depthM.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["frames_per_second"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["file_MB_per_frame"] = double(std::filesystem::file_size(file)) / 60.0 / 1e6;
}

// The structure check of a whole 60-frame recording (run at every open).
void BM_OniCheck(benchmark::State& state, adhuc::openni2::DepthCodec codec) {
  const auto file = recording(codec);
  for (auto _ : state) benchmark::DoNotOptimize(adhuc::openni2::checkOniRecording(file).size());
  state.counters["frames_per_second"] =
      benchmark::Counter(60.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}

// 60 simulated 640x480 frames with color as a bag, per depth encoding and
// chunk compression (what adhuc convert writes).
std::filesystem::path bagRecording(adhuc::bag::DepthEncoding depth, bool lz4) {
  const std::string key = std::to_string(int(depth)) + (lz4 ? "_lz4" : "") + ".bag";
  return cachedRecording(key, [&](const std::filesystem::path& f) {
    adhuc::sim::SceneSimulator sim(adhuc::sim::SimConfig::preset("paper"), 1);
    adhuc::bag::BagWriterOptions o;
    o.depth = depth;
    o.lz4 = lz4;
    adhuc::bag::BagWriter w(f, o);
    for (int i = 0; i < 60; ++i) w.write(*sim.next());
    w.finish();
  });
}

void BM_BagFileFrame(benchmark::State& state, adhuc::bag::DepthEncoding depth, bool lz4) {
  const auto file = bagRecording(depth, lz4);
  const auto spec = adhuc::bag::BagSpec::parse(file.string());
  auto src = std::make_unique<adhuc::bag::BagSource>(spec);
  for (auto _ : state) {
    auto f = src->next();
    if (!f) {
      state.PauseTiming();
      src = std::make_unique<adhuc::bag::BagSource>(spec);
      state.ResumeTiming();
      f = src->next();
    }
    if (!f || !f->hasColor()) {
      state.SkipWithError("the bag's frames did not read back with color");
      break;
    }
    benchmark::DoNotOptimize(f->depthM.data());
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["x_real_time_30Hz"] =
      benchmark::Counter(double(state.iterations()) / 30.0, benchmark::Counter::kIsRate);
  state.counters["file_MB_per_frame"] = double(std::filesystem::file_size(file)) / 60.0 / 1e6;
}

// Only in a build with ROS (adhuc::bag::available()).
const int bagBenchmarks = [] {
  if (!adhuc::bag::available()) return 0;
  using adhuc::bag::DepthEncoding;
  for (const auto& [name, depth, lz4] :
       {std::tuple{"BM_BagFileFrame/float32_lz4", DepthEncoding::Float32Metres, true},
        std::tuple{"BM_BagFileFrame/float32_uncompressed", DepthEncoding::Float32Metres, false},
        std::tuple{"BM_BagFileFrame/uint16mm_lz4", DepthEncoding::Uint16Millimetres, true}})
    benchmark::RegisterBenchmark(name, BM_BagFileFrame, depth, lz4)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  return 3;
}();

}  // namespace

BENCHMARK_CAPTURE(BM_OniFileFrame, none, adhuc::openni2::DepthCodec::None)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OniFileFrame, z16_table, adhuc::openni2::DepthCodec::Z16Table)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OniCheck, none, adhuc::openni2::DepthCodec::None)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_OniCheck, z16_table, adhuc::openni2::DepthCodec::Z16Table)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatorFrame, easy, "easy")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatorFrame, paper, "paper")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatorFrame, hard, "hard")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
