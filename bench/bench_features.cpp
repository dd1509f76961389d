// Human-centred feature detection and description (METHOD.md sec. 3-4), the
// engine's hot path. Issue 5's target: detection plus description for 3
// people at 640x480 at >= 30 frames/s (<= 33.3 ms per frame, median) on a
// 2-core machine with PoCL. Each kernel also runs alone, beside a memcpy of
// the same traffic measured in the same run, and on the CPU reference.
// Every backend's result is checked against the reference before timing.
// Run: build/bin/adhuc_bench_features --benchmark_repetitions=5  (docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "adhuc/backend.hpp"
#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/representation.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/pipeline.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/sources/simulator.hpp"
#include "adhuc/tracking/tracker.hpp"
#include "bench_device.hpp"
#include "conformance/compare.hpp"
#include "description/hog3d_binning_op.hpp"
#include "recognition/nearest_word_op.hpp"
#include "saliency/local_maxima_op.hpp"
#include "saliency/saliency_response_op.hpp"

namespace {

using namespace adhuc;

std::unique_ptr<Backend> backendOrSkip(benchmark::State& state, const char* device) {
  try {
    return makeBackend(bench::deviceFor(device));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// ---- the whole stage over a simulated sequence -------------------------------

struct Recorded {
  std::uint64_t seed = 0;
  std::vector<RgbdFrame> frames;
  std::vector<std::vector<tracking::AffiliationRegion>> regions;
};

// Every run of a stage benchmark times the same frames once each: the
// recorded frames from kFirstTimedFrame on (the ones before warm the
// filters past their latency, untimed), so that every representation and
// repetition is timed on the same frames. (Before, a run took as many
// frames as Google Benchmark's iteration estimate gave, from the first:
// a 13 ms row 80 frames, a 31 ms row about 40, so the rows of one table
// were timed on different frames: docs/recognition.md.)
constexpr std::size_t kRecordedFrames = 120;
constexpr std::size_t kFirstTimedFrame = 30;  // above every representation's latency + 2
constexpr int kTimedFrames = int(kRecordedFrames - kFirstTimedFrame);

// 120 frames of the paper preset with 3 players (from frame 45: the first
// round's activity), localized and tracked once before timing: what the
// stage receives in the pipeline. The seed is the first from 1 whose
// stretch has all three players tracked in at least 90% of the frames.
Recorded record(std::uint64_t seed) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.players = 3;
  cfg.rounds = 1;
  sim::SceneSimulator s(cfg, seed);
  auto cpu = makeCpuReferenceBackend();
  PipelineParameters p;
  p.extractFeatures = false;  // the front half: localization and tracking
  Pipeline front(*cpu, p);
  Recorded out;
  out.seed = seed;
  while (auto f = s.next()) {
    auto regions = front.process(*f).regions;
    if (f->index < 45) continue;
    out.frames.push_back(std::move(*f));
    out.regions.push_back(std::move(regions));
    if (out.frames.size() == kRecordedFrames) break;
  }
  return out;
}

const Recorded& recorded() {
  static const Recorded r = [] {
    for (std::uint64_t seed = 1;; ++seed) {
      Recorded rec = record(seed);
      std::size_t full = 0;
      for (const auto& regions : rec.regions) full += regions.size() >= 3;
      if (full * 10 >= rec.regions.size() * 9 || seed == 20) return rec;
    }
  }();
  return r;
}

// One representation's feature stage (features::PersonFeatures, as train,
// eval and compare run it; AdHuC's is HumanCenteredFeatures).
void runStage(benchmark::State& state, const char* device, bool describe,
              features::Representation representation = features::Representation::AdHuC) {
  auto backend = backendOrSkip(state, device);
  if (!backend) return;
  const auto& rec = recorded();
  features::HumanCenteredFeatures::Parameters p;
  p.describe = describe;
  p = features::representationParameters(representation, p);
  auto extractor = std::make_unique<features::PersonFeatures>(representation, p);
  // One untimed pass builds every kernel; then warm up past the filter's latency.
  for (std::size_t j = 0; j < rec.frames.size(); ++j)
    extractor->process(*backend, rec.frames[j], rec.regions[j]);
  extractor = std::make_unique<features::PersonFeatures>(representation, p);
  if (std::size_t(extractor->latencyFrames() + 2) > kFirstTimedFrame) {
    state.SkipWithError("the representation's latency reaches past kFirstTimedFrame");
    return;
  }
  std::size_t i = 0;
  for (; i < kFirstTimedFrame; ++i) extractor->process(*backend, rec.frames[i], rec.regions[i]);
  std::size_t feats = 0, people = 0, timed = 0;
  std::vector<double> perFrame;
  for (auto _ : state) {
    if (i == rec.frames.size()) {  // only if the fixed count were overridden
      state.SkipWithError("more iterations than the recorded frames");
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = extractor->process(*backend, rec.frames[i], rec.regions[i]);
    perFrame.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    feats += out.size();
    people += rec.regions[i].size();
    ++timed;
    ++i;
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());  // items = frames
  state.counters["features_per_frame"] = double(feats) / double(std::max<std::size_t>(timed, 1));
  state.counters["people_per_frame"] = double(people) / double(std::max<std::size_t>(timed, 1));
  std::nth_element(perFrame.begin(), perFrame.begin() + long(perFrame.size() / 2), perFrame.end());
  if (!perFrame.empty()) state.counters["median_ms_per_frame"] = perFrame[perFrame.size() / 2];
  state.counters["seed"] = double(rec.seed);
  state.SetLabel(representation == features::Representation::AdHuC
                     ? backend->description().substr(0, 40)
                     : features::representationName(representation));
}

void BM_Features_OpenCl(benchmark::State& s) { runStage(s, "opencl", true); }
void BM_Features_CpuReference(benchmark::State& s) { runStage(s, "cpu", true); }
void BM_DetectionOnly_OpenCl(benchmark::State& s) { runStage(s, "opencl", false); }
// Every representation of Table I on the same frames and affiliation regions
// (the engine's localizer), detection and description: what the feature
// stage alone costs each one, without the localization, tracking, encoding
// and classification they share (docs/recognition.md, the frame-rate target).
void BM_Representation_OpenCl(benchmark::State& s) {
  runStage(s, "opencl", true, features::allRepresentations().at(std::size_t(s.range(0))));
}

// ---- the whole pipeline, as `adhuc run` does it per frame --------------------------
// Localization, tracking, features, descriptors, word assignment and the
// one-vs-all decision for every person over a 90-frame window, with the
// shipped model (issue 6's target: >= 30 frames/s for 3 people at 640x480).
// The whole pipeline as `adhuc run` runs it (adhuc::Pipeline with the
// shipped model): localization, tracking, features, words, windows and
// decisions, over the recorded frames. Arg: PipelineParameters::threads
// (2: the front half of frame t+1 beside the back half of frame t). The
// time per iteration is the wall time per frame of the whole pass.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void BM_WholePipeline_OpenCl(benchmark::State& state) {
  auto backend = backendOrSkip(state, "opencl");
  if (!backend) return;
  std::optional<recognition::ActivityModel> model;
  try {
    model = recognition::ActivityModel::load(ADHUC_DEFAULT_ACTIVITY_MODEL);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const auto& rec = recorded();
  PipelineParameters p;
  p.threads = int(state.range(0));
  auto pass = [&](Pipeline& pipe) {
    for (const auto& f : rec.frames) benchmark::DoNotOptimize(pipe.push(f));
    benchmark::DoNotOptimize(pipe.flush());
  };
  {
    Pipeline warm(*model, *backend, p);  // builds every kernel, untimed
    pass(warm);
  }
  // Then the timed pass from a fresh start, as `adhuc run` begins a stream.
  Pipeline pipe(*model, *backend, p);
  std::vector<double> perFrame;
  StageTimes stages;  // summed over the results, each stage's own clock
  int results = 0;
  auto add = [&](const std::optional<FrameResult>& r) {
    if (!r) return;
    stages.localizeMs += r->ms.localizeMs;
    stages.trackMs += r->ms.trackMs;
    stages.featuresMs += r->ms.featuresMs;
    stages.recognizeMs += r->ms.recognizeMs;
    ++results;
  };
  std::size_t i = 0;
  const double cpu0 = processCpuSeconds();
  const auto wall0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (i == rec.frames.size()) {  // only if the fixed count were overridden
      state.SkipWithError("more iterations than the recorded frames");
      break;
    }
    RgbdFrame frame = rec.frames[i++];  // the copy untimed: `adhuc run` moves its frames in
    const auto t0 = std::chrono::steady_clock::now();
    auto r = pipe.push(std::move(frame));
    auto last = i == rec.frames.size() ? pipe.flush() : std::nullopt;
    add(r);  // four additions; the results freed inside the timed span, as before
    add(last);
    r.reset(), last.reset();
    perFrame.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  // How many of the machine's cores the pass kept busy (every thread of the
  // process, PoCL's included): below the core count, the stages wait.
  state.counters["cores_busy"] =
      (processCpuSeconds() - cpu0) /
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::nth_element(perFrame.begin(), perFrame.begin() + long(perFrame.size() / 2), perFrame.end());
  if (!perFrame.empty()) state.counters["median_ms_per_frame"] = perFrame[perFrame.size() / 2];
  if (results > 0) {  // where a frame's time goes (with threads = 2 the halves overlap)
    state.counters["localize_ms"] = stages.localizeMs / results;
    state.counters["track_ms"] = stages.trackMs / results;
    state.counters["features_ms"] = stages.featuresMs / results;
    state.counters["recognize_ms"] = stages.recognizeMs / results;
  }
  state.counters["threads"] = double(p.threads);
  state.SetItemsProcessed(state.iterations());
}

// Many cameras in one process: Arg streams, each its own thread, Backend
// (the same OpenCL device) and Pipeline with the shipped model, over the
// same recorded frames, started together. One iteration is the whole run;
// counters: aggregate frames/s over all streams and each frame's latency
// (push to its result, median and 99th percentile over every stream).
void BM_Streams_OpenCl(benchmark::State& state) {
  const int streams = int(state.range(0));
  std::optional<recognition::ActivityModel> model;
  try {
    model = recognition::ActivityModel::load(ADHUC_DEFAULT_ACTIVITY_MODEL);
    makeBackend(bench::deviceFor("opencl"));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const auto& rec = recorded();
  std::vector<std::unique_ptr<Backend>> backends;
  for (int s = 0; s < streams; ++s) {
    backends.push_back(makeBackend(bench::deviceFor("opencl")));
    Pipeline warm(*model, *backends.back());  // builds every kernel, untimed
    for (const auto& f : rec.frames) warm.process(f);
  }
  std::vector<double> latencies;
  double wallS = 0;
  for (auto _ : state) {
    std::vector<std::vector<double>> perStream(static_cast<std::size_t>(streams));
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int s = 0; s < streams; ++s)
      threads.emplace_back([&, s] {
        Pipeline pipe(*model, *backends[std::size_t(s)]);
        for (const auto& f : rec.frames) {
          const auto a = std::chrono::steady_clock::now();
          benchmark::DoNotOptimize(pipe.process(f));
          perStream[std::size_t(s)].push_back(
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a)
                  .count());
        }
      });
    for (auto& t : threads) t.join();
    wallS += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& v : perStream) latencies.insert(latencies.end(), v.begin(), v.end());
  }
  std::sort(latencies.begin(), latencies.end());
  auto rank = [&](double q) {
    return latencies[std::min(latencies.size() - 1, std::size_t(q * double(latencies.size())))];
  };
  if (!latencies.empty()) {
    state.counters["latency_ms_p50"] = rank(0.5);
    state.counters["latency_ms_p99"] = rank(0.99);
    state.counters["aggregate_fps"] = double(latencies.size()) / wallS;
  }
  state.counters["streams"] = streams;
}

// ---- each kernel alone ------------------------------------------------------

// One person's affiliation region (a 1.7 m adult at 2.5 m: ~190 x 360 px).
const saliency::ResponseOp::Problem& responseProblem() {
  static const auto p =
      saliency::ResponseOp::makeProblem(640, 480, {220, 60, 190, 360}, 5.0, 3.0, 128, true, 42);
  return p;
}

const saliency::LocalMaximaOp::Problem& maximaProblem() {
  static const auto p =
      saliency::LocalMaximaOp::makeProblem(640, 480, {220, 60, 190, 360}, 5, false, 43);
  return p;
}

// Three people's worth of supports: 60 regions of the sizes people at 1.5-5 m give.
const description::Hog3dBinningOp::Problem& hog3dProblem() {
  static const auto p = description::Hog3dBinningOp::makeProblem(640, 480, 60, 8, 27, true, 44);
  return p;
}

template <class Op>
void runOp(benchmark::State& state, const char* device, const typename Op::Problem& p) {
  auto backend = backendOrSkip(state, device);
  if (!backend) return;
  const auto reference = Op::runReference(p);  // per problem: one template serves several
  if (auto diff = conformance::firstDifference(reference, Op::runOn(*backend, p))) {
    state.SkipWithError(("result differs from the reference: " + *diff).c_str());
    return;
  }
  for (auto _ : state) {
    auto out = Op::runOn(*backend, p);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(state.iterations() * std::int64_t(Op::bytesMoved(p)));
  state.counters["int_ops"] = benchmark::Counter(double(state.iterations()) * Op::operations(p),
                                                 benchmark::Counter::kIsRate);
  state.SetLabel(p.label.substr(0, 60));
}

void BM_Response_OpenCl(benchmark::State& s) {
  runOp<saliency::ResponseOp>(s, "opencl", responseProblem());
}
void BM_Response_CpuReference(benchmark::State& s) {
  runOp<saliency::ResponseOp>(s, "cpu", responseProblem());
}
void BM_LocalMaxima_OpenCl(benchmark::State& s) {
  runOp<saliency::LocalMaximaOp>(s, "opencl", maximaProblem());
}
void BM_LocalMaxima_CpuReference(benchmark::State& s) {
  runOp<saliency::LocalMaximaOp>(s, "cpu", maximaProblem());
}
void BM_Hog3d_OpenCl(benchmark::State& s) {
  runOp<description::Hog3dBinningOp>(s, "opencl", hog3dProblem());
}
void BM_Hog3d_CpuReference(benchmark::State& s) {
  runOp<description::Hog3dBinningOp>(s, "cpu", hog3dProblem());
}

const recognition::NearestWordOp::Problem& wordProblem(int words) {
  static std::map<int, recognition::NearestWordOp::Problem> problems;
  auto it = problems.find(words);
  if (it == problems.end())
    it = problems.emplace(words, recognition::NearestWordOp::makeProblem(4000, 1920, words, 45))
             .first;
  return it->second;
}
void BM_NearestWord_OpenCl(benchmark::State& s) {
  runOp<recognition::NearestWordOp>(s, "opencl", wordProblem(int(s.range(0))));
}
// A frame's encoding: its 12 descriptors against the paper's 1000 words.
void BM_NearestWordFrame_OpenCl(benchmark::State& s) {
  static const auto p = recognition::NearestWordOp::makeProblem(12, 1920, 1000, 47);
  runOp<recognition::NearestWordOp>(s, "opencl", p);
}

// A frame's decisions: three people's histograms against the shipped
// model's 268 training histograms of 1000 bins.
const recognition::ChiSquaredOp::Problem& chiProblem() {
  static const auto p = recognition::ChiSquaredOp::makeProblem(3, 268, 1000, 46);
  return p;
}
void BM_ChiSquared_OpenCl(benchmark::State& s) {
  runOp<recognition::ChiSquaredOp>(s, "opencl", chiProblem());
}
void BM_ChiSquared_CpuReference(benchmark::State& s) {
  runOp<recognition::ChiSquaredOp>(s, "cpu", chiProblem());
}

// The physical limit of a kernel that moves `bytes`: a memcpy of half of
// them (read half, write half).
void memcpyOf(benchmark::State& state, double bytesMoved) {
  const std::size_t bytes = std::size_t(bytesMoved / 2);
  std::vector<unsigned char> src(bytes, 1), dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * std::int64_t(2 * bytes));
}
void BM_MemoryCopy_ResponseTraffic(benchmark::State& s) {
  memcpyOf(s, saliency::ResponseOp::bytesMoved(responseProblem()));
}
void BM_MemoryCopy_Hog3dTraffic(benchmark::State& s) {
  memcpyOf(s, description::Hog3dBinningOp::bytesMoved(hog3dProblem()));
}

}  // namespace

// Wall time throughout: PoCL runs the kernels on its own threads.
// The stage and pipeline rows run a fixed count, one pass over their frames,
// which overrides --benchmark_min_time (--benchmark_repetitions for more).
#define ADHUC_ONE_PASS(name, frames) \
  BENCHMARK(name)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(frames)
ADHUC_ONE_PASS(BM_Features_OpenCl, kTimedFrames);
ADHUC_ONE_PASS(BM_DetectionOnly_OpenCl, kTimedFrames);
ADHUC_ONE_PASS(BM_WholePipeline_OpenCl, int(kRecordedFrames))->ArgName("threads")->Arg(1)->Arg(2);
BENCHMARK(BM_Streams_OpenCl)
    ->ArgName("streams")
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
ADHUC_ONE_PASS(BM_Representation_OpenCl, kTimedFrames)
    ->DenseRange(0, int(adhuc::features::allRepresentations().size()) - 1);
ADHUC_ONE_PASS(BM_Features_CpuReference, kTimedFrames);
BENCHMARK(BM_MemoryCopy_ResponseTraffic)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Response_OpenCl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Response_CpuReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LocalMaxima_OpenCl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LocalMaxima_CpuReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MemoryCopy_Hog3dTraffic)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Hog3d_OpenCl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Hog3d_CpuReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NearestWord_OpenCl)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NearestWordFrame_OpenCl)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ChiSquared_OpenCl)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ChiSquared_CpuReference)->Unit(benchmark::kMicrosecond)->UseRealTime();
// ADHUC_BENCH_STREAMS=8,16,32 adds those stream counts to BM_Streams_OpenCl's 1, 2, 4
// (a GPU serving many cameras; on a 2-core CPU each added stream costs a
// whole pass of its own).
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (const char* more = std::getenv("ADHUC_BENCH_STREAMS")) {
    std::stringstream list(more);
    for (std::string item; std::getline(list, item, ',');) {
      char* end = nullptr;
      const long n = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end || n < 1 || n > 256) {
        std::fprintf(stderr, "ADHUC_BENCH_STREAMS: '%s' is not a stream count (1 to 256)\n",
                     item.c_str());
        return 1;
      }
      if (n == 1 || n == 2 || n == 4) continue;  // registered with the others
      benchmark::RegisterBenchmark("BM_Streams_OpenCl", BM_Streams_OpenCl)
          ->ArgName("streams")
          ->Arg(int(n))
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
