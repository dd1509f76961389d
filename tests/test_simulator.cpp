// The Simon Says simulator: deterministic, labelled consistently, each part
// switchable, and written as a dataset the ARMI reader accepts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/open.hpp"
#include "adhuc/sources/simulator.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {

sim::SimConfig shortScene(const std::string& preset = "paper") {
  auto c = sim::SimConfig::preset(preset);
  c.rounds = 1;
  c.roundSeconds = 0.6;
  c.restSeconds = 0.1;
  return c;
}

bool sameFrame(const RgbdFrame& a, const RgbdFrame& b) {
  return a.depthM.sizeBytes() == b.depthM.sizeBytes() &&
         std::memcmp(a.depthM.data(), b.depthM.data(), a.depthM.sizeBytes()) == 0 &&
         std::memcmp(a.color.data(), b.color.data(), a.color.sizeBytes()) == 0 &&
         *a.truth == *b.truth;
}

}  // namespace

TEST(Simulator, SameSeedSameFramesOtherSeedOtherScene) {
  sim::SceneSimulator a(shortScene(), 5), b(shortScene(), 5), c(shortScene(), 6);
  ASSERT_EQ(a.frameCount(), b.frameCount());
  EXPECT_EQ(a.segments(), b.segments());
  for (int i = 0; i < 4; ++i) {
    const auto fa = a.next(), fb = b.next(), fc = c.next();
    ASSERT_TRUE(fa && fb && fc);
    EXPECT_TRUE(sameFrame(*fa, *fb)) << "frame " << i;
    EXPECT_FALSE(sameFrame(*fa, *fc)) << "frame " << i;
  }
}

TEST(Simulator, FramesAre640x480At30HzWithConsistentTruth) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.rounds = 2;
  sim::SceneSimulator s(cfg, 11);
  EXPECT_EQ(s.camera().width, 640);
  EXPECT_EQ(s.camera().height, 480);
  EXPECT_EQ(s.camera().fps, 30.0);
  const auto& labels = s.segments();
  EXPECT_GE(labels.people.size(), 2u);
  EXPECT_LE(labels.people.size(), 3u);
  std::size_t instances = 0;
  for (const auto& p : labels.people)
    for (const auto& g : p.segments) {
      ++instances;
      EXPECT_NE(std::find(sim::activities().begin(), sim::activities().end(), g.activity),
                sim::activities().end());
      EXPECT_GE(g.start, 0);
      EXPECT_LT(g.end, s.frameCount());
      EXPECT_GT(g.end - g.start, 25);
    }
  EXPECT_GE(instances, labels.people.size() * cfg.rounds * 3 / 4);
  std::int64_t n = 0;
  while (auto f = s.next()) {
    if (n++ % 29) continue;  // a sample of frames
    ASSERT_TRUE(f->truth.has_value());
    EXPECT_TRUE(f->hasColor());
    std::size_t valid = 0;
    for (float z : f->depthM.pixels()) {
      ASSERT_TRUE(z == 0.0f || (z >= 0.5f && z <= 8.0f))
          << z;  // the Kinect's range, else no reading
      valid += z > 0;
    }
    EXPECT_GT(valid, f->depthM.pixelCount() / 2);
    for (const auto& p : *f->truth) {
      EXPECT_GE(p.box.x, 0);
      EXPECT_GE(p.box.y, 0);
      EXPECT_LE(p.box.x + p.box.width, 640);
      EXPECT_LE(p.box.y + p.box.height, 480);
      EXPECT_GT(p.center[2], 0.8);
      EXPECT_LT(p.center[2], cfg.maxDepthM + 1.5);
      ASSERT_TRUE(p.visible.has_value());
      EXPECT_GT(*p.visible, 0.0);
      EXPECT_LE(*p.visible, 1.0);
    }
  }
  EXPECT_EQ(n, s.frameCount());
}

TEST(Simulator, SwitchedOffTheSceneIsStaticAndNoiseFree) {
  auto c = shortScene("easy");
  c.sensorNoise = false;
  c.players = 1;
  c.followProbability = 0.0, c.deviateProbability = 0.0;  // the player stands still
  sim::SceneSimulator s(c, 3);
  const auto f0 = s.next(), f1 = s.next();
  // A still scene: outside the player's box nothing changes (the player sways a little).
  ASSERT_EQ(f0->truth->size(), 1u);
  const Rect box = f0->truth->front().box;
  std::size_t outside = 0, changed = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      if (x >= box.x - 3 && x < box.x + box.width + 3 && y >= box.y - 3 &&
          y < box.y + box.height + 3)
        continue;
      ++outside;
      changed +=
          f0->depthM.at(x, y) != f1->depthM.at(x, y) || !(f0->color.at(x, y) == f1->color.at(x, y));
    }
  EXPECT_GT(outside, 200000u);
  EXPECT_EQ(changed, 0u);
}

TEST(Simulator, ScreensChangeAndNoiseQuantizesDepth) {
  auto c = shortScene("paper");
  c.roundSeconds = 2.0;  // at least the 41 frames compared below
  c.cameraPanDeg = 0, c.cameraMoveM = 0, c.illuminationChange = false, c.robotObstacle = false;
  c.sensorNoise = false;
  sim::SceneSimulator quiet(c, 21);
  auto c2 = c;
  c2.dynamicBackground = false;
  sim::SceneSimulator noScreens(c2, 21);
  // Frames 0 and 40 differ in color on the screens only where there are screens.
  ASSERT_GT(quiet.frameCount(), 41);
  RgbdFrame a0 = *quiet.next(), b0 = *noScreens.next();
  for (int i = 0; i < 39; ++i) quiet.next(), noScreens.next();
  RgbdFrame a1 = *quiet.next(), b1 = *noScreens.next();
  auto changed = [](const RgbdFrame& x, const RgbdFrame& y) {
    std::size_t n = 0;
    for (int yy = 0; yy < 200; ++yy)  // above the players' heads and hands: the back wall
      for (int xx = 0; xx < 640; ++xx) n += !(x.color.at(xx, yy) == y.color.at(xx, yy));
    return n;
  };
  EXPECT_GT(changed(a0, a1), changed(b0, b1) + 500);

  auto c3 = c;
  c3.sensorNoise = true;
  sim::SceneSimulator noisy(c3, 21);
  const RgbdFrame n0 = *noisy.next();
  std::size_t onGrid = 0, valid = 0;
  for (float z : n0.depthM.pixels()) {
    if (z <= 0) continue;
    ++valid;
    const float d = 350.9f / z;  // disparity levels
    onGrid += std::abs(d - std::round(d)) < 1e-3f;
  }
  EXPECT_GT(onGrid, valid * 99 / 100);
  std::size_t holes = 0;
  for (float z : n0.depthM.pixels()) holes += z == 0;
  std::size_t holesQuiet = 0;
  for (float z : a0.depthM.pixels()) holesQuiet += z == 0;
  EXPECT_GT(holes, holesQuiet + 200);  // shadows and edge drop-outs
}

TEST(Simulator, BenchmarkHasAtLeast500InstancesSplitInHalves) {
  std::size_t total = 0, train = 0;
  const auto seeds = sim::benchmarkSeeds();
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    sim::SceneSimulator s(sim::SimConfig::preset("paper"), seeds[i]);
    for (const auto& p : s.segments().people) {
      total += p.segments.size();
      if (i % 2 == 0) train += p.segments.size();
    }
  }
  EXPECT_GE(total, 500u);
  EXPECT_NEAR(double(train) / double(total), 0.5, 0.05);
}

// Sized so that a 3-point difference between two rows is significant with
// up to 15% of the test instances discordant (docs/benchmark.md, "Sizing"):
// at least 720 test instances; the benchmark's scenes first, in its splits.
TEST(Simulator, TheLargeBenchmarkHoldsTheBenchmarkAndEnoughTestInstances) {
  const auto small = sim::benchmarkSeeds(), large = sim::largeBenchmarkSeeds();
  ASSERT_GT(large.size(), small.size());
  EXPECT_TRUE(std::equal(small.begin(), small.end(), large.begin()));
  std::size_t test = 0, total = 0;
  for (std::size_t i = 0; i < large.size(); ++i) {
    const sim::SceneSimulator scene(sim::SimConfig::preset("paper"), large[i]);
    for (const auto& p : scene.segments().people) {
      total += p.segments.size();
      if (i % 2 == 1) test += p.segments.size();
    }
  }
  EXPECT_GE(test, 720u);
  EXPECT_NEAR(double(test) / double(total), 0.5, 0.05);
  const auto opened = openSequences("sim:benchmark-large", armi::Split::Test);
  EXPECT_EQ(opened.size(), large.size() / 2);
  EXPECT_EQ(opened.front().name, "sim:paper:" + std::to_string(large[1]));
}

// depth-only:SPEC reads any source without its color: the same depth, truth
// and labels, no color, and a name and identity of its own (a feature cache
// made from the colored source is not taken for it).
TEST(Simulator, DepthOnlySourcesDropTheColorAndNothingElse) {
  const auto plain = openSequences("sim:paper:3");
  const auto depth = openSequences("depth-only:sim:paper:3");
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(depth.size(), 1u);
  EXPECT_EQ(depth[0].name, "depth-only:sim:paper:3");
  EXPECT_NE(depth[0].identity, plain[0].identity);
  auto a = plain[0].open();
  auto b = depth[0].open();
  EXPECT_EQ(b->name(), "depth-only:" + a->name());
  for (int n = 0; n < 3; ++n) {
    const auto fa = a->next(), fb = b->next();
    ASSERT_TRUE(fa && fb);
    EXPECT_TRUE(fa->hasColor());
    EXPECT_FALSE(fb->hasColor());
    EXPECT_EQ(fb->index, fa->index);
    ASSERT_EQ(fb->depthM.pixels().size(), fa->depthM.pixels().size());
    EXPECT_EQ(std::memcmp(fb->depthM.data(), fa->depthM.data(), fa->depthM.pixels().size_bytes()),
              0);
    ASSERT_TRUE(fb->truth.has_value());
    EXPECT_EQ(fb->truth->size(), fa->truth->size());
  }
  EXPECT_NE(b->activityLabels(), nullptr);
  EXPECT_NE(b->pixelObjectLabels(), nullptr);
  EXPECT_EQ(openSequences("depth-only:sim:benchmark", armi::Split::Test).size(),
            openSequences("sim:benchmark", armi::Split::Test).size());
  EXPECT_THROW(openSequences("depth-only:sim:nosuchpreset"), InvalidArgument);
}

TEST(Simulator, WrittenSceneIsAnArmiDataset) {
  const fs::path dir = fs::temp_directory_path() / ("adhuc_sim_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::writeDataset(shortScene(), {1, 2}, true, dir);  // about 30 frames each
  const auto summary = armi::check(dir);
  EXPECT_EQ(summary.sequences, 2u);
  EXPECT_FALSE(summary.depthOnly);
  const auto index = armi::readIndex(dir);
  EXPECT_EQ(index.activities, sim::activities());
  EXPECT_EQ(index.sequences[0].split, armi::Split::Train);
  EXPECT_EQ(index.sequences[1].split, armi::Split::Test);
  // The labels read back are the simulator's.
  armi::SequenceSource seq(dir / index.sequences[0].id, index.activities);
  sim::SceneSimulator s(shortScene(), 1);
  EXPECT_EQ(seq.labels().people, s.segments().people);
  EXPECT_EQ(seq.frameCount(), s.frameCount());
  fs::remove_all(dir);
}

TEST(Simulator, BadConfigurationsAreRejected) {
  auto c = sim::SimConfig::preset("paper");
  c.minDepthM = 0.2;
  EXPECT_THROW(sim::SceneSimulator(c, 1), InvalidArgument);
  EXPECT_THROW(sim::SimConfig::preset("impossible"), InvalidArgument);
}
