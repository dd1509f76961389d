// adhuc::Pipeline, the frame flow as users link it: the states and
// activities it reports, two threads against one (byte for byte), four
// streams at once in one process, and the bad input it refuses.
#include "adhuc/pipeline.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <thread>

#include "adhuc/backend.hpp"
#include "adhuc/device.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/sources/pcd_sequence.hpp"
#include "adhuc/sources/simulator.hpp"
#include "error_of.hpp"
#include "shared_data.hpp"

namespace {

using namespace adhuc;

const recognition::ActivityModel& shippedModel() {
  static const auto m = recognition::ActivityModel::load(
      std::filesystem::path(ADHUC_SOURCE_DIR) / "models" / "activity_sim.json");
  return m;
}

std::vector<RgbdFrame> simFrames(std::uint64_t seed, std::int64_t first, std::size_t count) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.players = 3;
  sim::SceneSimulator s(cfg, seed);
  std::vector<RgbdFrame> out;
  while (auto f = s.next()) {
    if (f->index < first) continue;
    out.push_back(std::move(*f));
    if (out.size() == count) break;
  }
  return out;
}

// Everything a result says, as bytes where it is numbers: two runs that give
// the same string gave the same results.
std::string fingerprint(const FrameResult& r) {
  std::string s = std::to_string(r.frame) + "|";
  auto bytes = [&](const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); };
  for (const auto& reg : r.regions) {
    bytes(&reg.id, sizeof reg.id);
    bytes(&reg.box, sizeof reg.box);
    bytes(reg.centroid.data(), sizeof reg.centroid);
  }
  for (const auto& p : r.people) {
    s += std::to_string(p.id) + trackStateName(p.state);
    bytes(p.position.data(), sizeof p.position);
    if (p.activity) {
      s += p.activity->label + std::to_string(p.activity->windowFeatures);
      bytes(p.activity->scores.data(), p.activity->scores.size() * sizeof(double));
      bytes(&p.activity->windowFill, sizeof(double));
    }
  }
  for (const auto& f : r.features) {
    s += std::to_string(f.person) + "," + std::to_string(f.frame) + "," + std::to_string(f.x) +
         "," + std::to_string(f.y) + ";";
    bytes(f.descriptor.data(), f.descriptor.size() * sizeof(float));
  }
  return s;
}

std::vector<std::string> runAll(Backend& backend, const std::vector<RgbdFrame>& frames,
                                int threads) {
  PipelineParameters p;
  p.threads = threads;
  Pipeline pipe(shippedModel(), backend, p);
  std::vector<std::string> out;
  for (const auto& f : frames)
    if (auto r = pipe.push(f)) {
      EXPECT_TRUE(r->input.has_value());
      EXPECT_EQ(r->input->index, r->frame);
      out.push_back(fingerprint(*r));
    }
  if (auto r = pipe.flush()) out.push_back(fingerprint(*r));
  return out;
}

TEST(Pipeline, ReportsTentativeThenConfirmedPeopleAndTheirActivities) {
  auto backend = makeBackend(DeviceSelection::parse("auto"));
  const auto frames = simFrames(3, 40, 60);
  Pipeline pipe(shippedModel(), *backend);
  EXPECT_TRUE(pipe.hasModel());
  EXPECT_EQ(pipe.activities(), shippedModel().activities);
  const FrameResult first = pipe.process(frames[0]);
  // Nobody is confirmed in the first frame of a stream (confirmFrames 5).
  EXPECT_TRUE(first.regions.empty());
  ASSERT_FALSE(first.people.empty());
  for (const auto& p : first.people) EXPECT_EQ(p.state, TrackState::Tentative);
  bool decided = false;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const FrameResult r = pipe.process(frames[i]);
    EXPECT_EQ(r.frame, frames[i].index);
    for (const auto& p : r.people) {
      if (p.region < 0) {
        EXPECT_NE(p.state, TrackState::Confirmed);
        EXPECT_FALSE(p.activity.has_value());
        continue;
      }
      EXPECT_EQ(p.state, TrackState::Confirmed);
      EXPECT_EQ(r.regions[std::size_t(p.region)].id, p.id);
      ASSERT_TRUE(p.activity.has_value());  // with a model, everyone in view
      if (p.activity->label.empty()) continue;
      decided = true;
      EXPECT_EQ(p.activity->scores.size(), shippedModel().activities.size());
      EXPECT_GT(p.activity->windowFeatures, 0);
      EXPECT_GT(p.activity->windowFill, 0.0);
      EXPECT_LE(p.activity->windowFill, 1.0);
    }
    for (const auto& f : r.features) EXPECT_EQ(f.frame, r.frame - pipe.latencyFrames());
  }
  EXPECT_TRUE(decided) << "no activity decided in 60 frames of three players";
}

// A temporal-pyramid model while streaming: each person's scores are the
// model's decisions on the pyramid of their window's words, cells cut over
// the window's frames (here every feature so far: 50 frames, a 90-frame window).
TEST(Pipeline, ATemporalPyramidModelScoresEachWindowByItsCells) {
  auto backend = makeBackend(DeviceSelection::parse("auto"));
  recognition::ActivityModel m = shippedModel();
  m.temporalLevels = 2;
  const Image<float>& flat = shippedModel().trainingHistograms;
  Image<float> wide(m.histogramBins(), flat.height());
  for (int i = 0; i < flat.height(); ++i)
    for (int b = 0; b < wide.width(); ++b) wide.at(b, i) = flat.at(b % flat.width(), i);
  m.trainingHistograms = wide;  // the support vectors' histograms, in each cell
  Pipeline pipe(m, *backend);
  std::map<int, recognition::DescriptorMatrix> descriptors;
  std::map<int, std::vector<std::int64_t>> frames;
  int checked = 0;
  for (const auto& f : simFrames(3, 40, 50)) {
    const FrameResult r = pipe.process(f);
    for (const auto& ft : r.features) {
      descriptors.try_emplace(ft.person, description::kDescriptorLength)
          .first->second.add(ft.descriptor);
      frames[ft.person].push_back(ft.frame);
    }
    for (const auto& p : r.people) {
      if (p.region < 0 || !p.activity || p.activity->label.empty()) continue;
      const auto words = recognition::assignWords(*backend, descriptors.at(p.id), m.codebook);
      const std::vector<int> channels(words.size(), 0);
      const auto h = m.histogram(words, channels, frames.at(p.id));
      const auto d = m.decisions(*backend, recognition::histogramRows({h}, m.histogramBins()));
      ASSERT_EQ(p.activity->scores.size(), std::size_t(d.width()));
      for (int a = 0; a < d.width(); ++a) EXPECT_EQ(p.activity->scores[std::size_t(a)], d.at(a, 0));
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(Pipeline, TwoThreadsGiveTheOneThreadResultsByteForByte) {
  auto backend = makeBackend(DeviceSelection::parse("auto"));
  const auto frames = simFrames(5, 30, 80);
  const auto one = runAll(*backend, frames, 1);
  const auto two = runAll(*backend, frames, 2);
  ASSERT_EQ(one.size(), frames.size());
  ASSERT_EQ(two.size(), frames.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i], two[i]) << "frame " << i;
}

// warmUp runs a simulated scene on a Pipeline of its own until it has
// decided activities (so every kernel has run once on the Backend), and the
// stream's own results do not move, even when it is called mid-stream.
TEST(Pipeline, WarmingUpLeavesTheStreamsResultsAsTheyWere) {
  const auto frames = simFrames(5, 30, 40);
  auto reference = makeBackend(DeviceSelection::parse("auto"));
  const auto want = runAll(*reference, frames, 2);
  auto backend = makeBackend(DeviceSelection::parse("auto"));
  PipelineParameters p;
  p.threads = 2;
  Pipeline pipe(shippedModel(), *backend, p);
  const int ran = pipe.warmUp();
  const bool builds = backend->kind() != BackendKind::CpuReference;
  if (builds) {
    EXPECT_GT(ran, pipe.latencyFrames());  // features, then a decision
    EXPECT_LT(ran, 150);                   // reached one before its limit
  } else {
    EXPECT_EQ(ran, 0);  // the CPU reference has no kernels to build
  }
  std::vector<std::string> got;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (auto r = pipe.push(frames[i])) got.push_back(fingerprint(*r));
    if (i == 20) {
      EXPECT_EQ(pipe.warmUp(40) > 0, builds);  // a frame in flight meanwhile
    }
  }
  if (auto r = pipe.flush()) got.push_back(fingerprint(*r));
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], want[i]) << "frame " << i;
  Pipeline noModel(*backend);
  EXPECT_EQ(noModel.warmUp(), 0);  // no activities to decide: nothing to warm
}

// A model trained on the paper's baseline with another window model than
// the one the baseline runs is refused on color frames; warming up runs the
// simulated scene without its color, so it neither throws nor hides the
// refusal from the stream.
TEST(Pipeline, WarmingUpWithAMismatchedWindowModelRunsOnDepth) {
  recognition::ActivityModel model = shippedModel();
  model.localizer = localization::LocalizerKind::Baseline;
  model.baselineModel = "opencv";
  model.baselineModelFingerprint.clear();  // compared by name
  auto backend = makeBackend(DeviceSelection::parse("auto"));
  Pipeline pipe(model, *backend);
  int ran = -1;
  EXPECT_NO_THROW(ran = pipe.warmUp(12));
  EXPECT_EQ(ran, backend->kind() == BackendKind::CpuReference ? 0 : 12);
  const auto frames = simFrames(5, 30, 1);
  try {
    pipe.push(frames.front());
    FAIL() << "a color frame was taken with a mismatched window model";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("has color, where the baseline runs"), std::string::npos)
        << e.what();
  }
}

// One pipeline per camera, four at once in one process, each with its own
// Backend on the same device (a Backend serves one thread): each stream's
// results are those it gives alone. tools/tsan.sh runs this under
// ThreadSanitizer.
TEST(Pipeline, FourStreamsAtOnceGiveTheirOwnResults) {
  std::vector<std::vector<RgbdFrame>> streams;
  for (std::uint64_t seed : {11, 12, 13, 14}) streams.push_back(simFrames(seed, 30, 24));
  std::vector<std::vector<std::string>> alone(streams.size()), together(streams.size());
  {
    auto backend = makeBackend(DeviceSelection::parse("auto"));
    for (std::size_t s = 0; s < streams.size(); ++s)
      alone[s] = runAll(*backend, streams[s], 1);
  }
  std::vector<std::thread> threads;
  for (std::size_t s = 0; s < streams.size(); ++s)
    threads.emplace_back([&, s] {
      auto backend = makeBackend(DeviceSelection::parse("auto"));
      together[s] = runAll(*backend, streams[s], s % 2 ? 2 : 1);
    });
  for (auto& t : threads) t.join();
  for (std::size_t s = 0; s < streams.size(); ++s) EXPECT_EQ(alone[s], together[s]) << s;
}

TEST(Pipeline, WithoutAModelLocalizesTracksAndDescribes) {
  auto backend = makeCpuReferenceBackend();
  const auto frames = simFrames(3, 40, 12);
  PipelineParameters p;
  p.extractFeatures = false;
  Pipeline front(*backend, p);
  EXPECT_FALSE(front.hasModel());
  EXPECT_EQ(front.latencyFrames(), 0);
  std::size_t people = 0;
  for (const auto& f : frames) {
    const auto r = front.process(f);
    EXPECT_TRUE(r.features.empty());
    for (const auto& q : r.people) EXPECT_FALSE(q.activity.has_value());
    people = std::max(people, r.regions.size());
  }
  EXPECT_EQ(people, 3u);
}

TEST(Pipeline, OnePointCloudReportsWhatItSees) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  auto backend = makeCpuReferenceBackend();
  const RgbdFrame f = pcd::readOrganizedPcd(sharedData("pcl/five_people.pcd")).frame;
  PipelineParameters p;
  p.sourceFrames = 1;
  Pipeline pipe(shippedModel(), *backend, p);
  const auto r = pipe.process(f);
  EXPECT_EQ(r.regions.size(), 5u);
  // A stream of unknown length waits for its confirmation frames.
  Pipeline stream(shippedModel(), *backend);
  EXPECT_TRUE(stream.process(f).regions.empty());
}

TEST(Pipeline, RefusesFramesOfAnotherSizeOrWithoutDepth) {
  auto backend = makeCpuReferenceBackend();
  const auto frames = simFrames(3, 0, 2);
  Pipeline pipe(*backend);
  pipe.process(frames[0]);
  RgbdFrame small = frames[1];
  small.depthM = Image<float>(320, 240, 2.0f);
  small.color = {};
  const std::string size = errorOf([&] { pipe.process(small); });
  EXPECT_NE(size.find("frame 1 is 320x240"), std::string::npos) << size;
  EXPECT_NE(size.find("640x480"), std::string::npos) << size;
  // Frames come in order.
  const std::string order = errorOf([&] { pipe.process(frames[0]); });
  EXPECT_NE(order.find("frame 0 after frame 0"), std::string::npos) << order;
  // After reset() it is a new stream, of any size.
  pipe.reset();
  EXPECT_EQ(errorOf([&] { pipe.process(small); }), "");

  Pipeline other(*backend);
  RgbdFrame empty = frames[0];
  empty.depthM = {};
  const std::string depth = errorOf([&] { other.process(empty); });
  EXPECT_NE(depth.find("frame 0 has no depth"), std::string::npos) << depth;
}

TEST(Pipeline, RefusesARepresentationOtherThanTheModels) {
  auto backend = makeCpuReferenceBackend();
  PipelineParameters p;
  p.representation = features::Representation::DepthCuboid;
  const std::string e = errorOf([&] { Pipeline(shippedModel(), *backend, p); });
  EXPECT_NE(e.find("representation adhuc"), std::string::npos) << e;
  EXPECT_NE(e.find("depth-cuboid"), std::string::npos) << e;
  p.representation.reset();
  p.threads = 3;
  EXPECT_NE(errorOf([&] { Pipeline(shippedModel(), *backend, p); }).find("threads"),
            std::string::npos);
}

TEST(Pipeline, TheBirthMarginIsTheShippedRejectorsOnly) {
  auto backend = makeCpuReferenceBackend();
  const float shipped = tracking::Tracker::Parameters{}.birthHogMargin;
  EXPECT_EQ(Pipeline(*backend).tracker().parameters().birthHogMargin, shipped);
  PipelineParameters p;
  p.engine.hog = std::make_shared<const localization::HogModel>(
      localization::HogModel::openCvPedestrian());
  EXPECT_EQ(Pipeline(*backend, p).tracker().parameters().birthHogMargin, 0.0f);
  p.birthHogMargin = 0.7f;
  EXPECT_EQ(Pipeline(*backend, p).tracker().parameters().birthHogMargin, 0.7f);
}

}  // namespace
