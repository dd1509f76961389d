// The human-centred features and the adaptive HOG3D descriptor (METHOD.md
// sec. 3-4): each piece against its definition, Proposition 1, and the
// stage's promises on simulated scenes (no background features; adaptive
// support sizes).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>

#include "adhuc/backend.hpp"
#include "adhuc/description/hog3d.hpp"
#include "adhuc/description/support_depth.hpp"
#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/representation.hpp"
#include "adhuc/kernel_abi.h"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/saliency/frame_history.hpp"
#include "adhuc/sources/simulator.hpp"
#include "adhuc/tracking/tracker.hpp"

using namespace adhuc;
using namespace adhuc::saliency;
using namespace adhuc::description;

namespace {

// A history of `n` frames whose samples come from f(x, y, t); depth 2 m everywhere.
template <class F>
FrameHistory syntheticHistory(int w, int h, int n, F f, bool color = true) {
  FrameHistory history(n);
  for (int t = 0; t < n; ++t) {
    ChannelFrame c;
    c.index = t;
    c.depthM = Image<float>(w, h, 2.0f);
    c.depthCm = Image<std::uint16_t>(w, h);
    if (color) c.intensity = Image<std::uint16_t>(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        c.depthCm.at(x, y) = std::uint16_t(f(x, y, t));
        if (color) c.intensity.at(x, y) = std::uint16_t(f(x, y, t));
      }
    history.push(std::move(c));
  }
  return history;
}

std::unique_ptr<Backend> fastestBackend() { return makeBackend(DeviceSelection::parse("auto")); }

}  // namespace

// The depth channel in centimetres: lround(z * 100) in double, capped at
// ADHUC_MAX_SAMPLE, 0 without a (finite, positive) reading; for the floats
// of 0 to 10.5 m in steps of 257 ulps (about 760,000), the floats either side of
// each half centimetre, and past the cap (libm's lround overflowed past
// 9.2e16 m, where the channel once read 0).
TEST(ChannelFrame, DepthInCentimetresRoundsAsLroundAndCaps) {
  std::vector<float> zs;
  for (float z = 1e-6f; z < 10.5f;) {
    zs.push_back(z);
    z = std::bit_cast<float>(std::bit_cast<std::uint32_t>(z) + 257u);  // positive: 257 ulps up
  }
  for (int cm = 0; cm <= 1100; ++cm)
    for (float z = float((cm + 0.5) / 100.0), k = 0; k < 4; ++k, z = std::nextafter(z, 0.0f))
      zs.push_back(z), zs.push_back(std::nextafter(z, 11.0f));
  const std::size_t checked = zs.size();
  for (float z : {20.0f, 1e17f, 3e38f, std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                  0.0f, -1.0f})
    zs.push_back(z);
  RgbdFrame f;
  f.depthM = Image<float>(int(zs.size()), 1);
  for (std::size_t i = 0; i < zs.size(); ++i) f.depthM.data()[i] = zs[i];
  const auto c = saliency::makeChannelFrame(f);
  for (std::size_t i = 0; i < checked; ++i) {
    const long want = std::min<long>(ADHUC_MAX_SAMPLE, std::lround(double(zs[i]) * 100.0));
    ASSERT_EQ(long(c.depthCm.data()[i]), want) << "z " << zs[i];
  }
  for (std::size_t i = checked; i < checked + 3; ++i)  // far: the cap
    EXPECT_EQ(c.depthCm.data()[i], ADHUC_MAX_SAMPLE) << "z " << zs[i];
  for (std::size_t i = checked + 3; i < zs.size(); ++i)  // no reading
    EXPECT_EQ(c.depthCm.data()[i], 0) << "z " << zs[i];
  EXPECT_GT(checked, 750000u);
}

// Every float bit pattern, in frames of 2^22 pixels (about 20 s: label long).
TEST(ChannelFrameLong, DepthInCentimetresIsLroundForEveryFloat) {
  RgbdFrame f;
  f.depthM = Image<float>(4096, 1024);
  const std::size_t n = f.depthM.pixelCount();
  std::uint64_t wrong = 0;
  for (std::uint64_t first = 0; first < (std::uint64_t(1) << 32); first += n) {
    for (std::size_t i = 0; i < n; ++i)
      f.depthM.data()[i] = std::bit_cast<float>(std::uint32_t(first + i));
    const auto c = saliency::makeChannelFrame(f);
    for (std::size_t i = 0; i < n; ++i) {
      const float z = f.depthM.data()[i];
      const long want = !(std::isfinite(z) && z > 0.0f) ? 0
                        : !(double(z) * 100.0 < ADHUC_MAX_SAMPLE)
                            ? ADHUC_MAX_SAMPLE
                            : std::min<long>(ADHUC_MAX_SAMPLE, std::lround(double(z) * 100.0));
      if (long(c.depthCm.data()[i]) != want && ++wrong <= 5)
        ADD_FAILURE() << "z " << z << " (bits " << std::hex << (first + i) << std::dec
                      << "): " << c.depthCm.data()[i] << ", lround " << want;
    }
  }
  EXPECT_EQ(wrong, 0u);
}

// Channels made beforehand (Pipeline's front half) must be the frame's.
TEST(ChannelFrame, ChannelsOfAnotherFrameAreRefused) {
  auto backend = makeCpuReferenceBackend();
  features::PersonFeatures stage(features::Representation::AdHuC, {});
  RgbdFrame f;
  f.index = 5;
  f.depthM = Image<float>(8, 6, 2.0f);
  RgbdFrame other = f;
  other.index = 4;
  try {
    stage.process(*backend, f, {}, saliency::makeChannelFrame(other));
    FAIL() << "accepted the channels of frame 4 for frame 5";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("of frame 4 (8x6, depth only), not of frame 5"),
              std::string::npos)
        << e.what();
  }
  other = f;
  other.depthM = Image<float>(8, 7, 2.0f);
  EXPECT_THROW(stage.process(*backend, f, {}, saliency::makeChannelFrame(other)), InvalidArgument);
  EXPECT_NO_THROW(stage.process(*backend, f, {}, saliency::makeChannelFrame(f)));
}

TEST(GaborTaps, QuadraturePairOfEquationFive) {
  const GaborTaps g = GaborTaps::make(3.0);
  EXPECT_EQ(g.radius, 9);                                          // ceil(3 tau)
  EXPECT_DOUBLE_EQ(g.omega, 0.2);                                  // 0.6 / tau
  EXPECT_EQ(std::accumulate(g.even.begin(), g.even.end(), 0), 0);  // no response to stillness
  EXPECT_EQ(std::accumulate(g.odd.begin(), g.odd.end(), 0), 0);
  // omega = 0.2 cycles per frame: cos(2 pi 0.2 k) > 0 at k = 0, 1 and < 0 at k = 2.
  EXPECT_GT(g.even[9], 0);
  EXPECT_GT(g.even[10], 0);
  EXPECT_LT(g.even[11], 0);
  EXPECT_EQ(g.odd[9], 0);
  EXPECT_GT(g.odd[10], 0);
  EXPECT_THROW(GaborTaps::make(0.0), InvalidArgument);
  EXPECT_THROW(GaborTaps::make(20.0), InvalidArgument);  // radius 60 > 31
}

TEST(IntegerSquareRoot, ExactOverTheWholeRangeTheDescriptorUses) {
  // |g|^2 <= 3 * 1023^2 (kernel_abi.h); check far beyond it.
  for (adhuc_i32 v = 0; v < (1 << 23); v += 1 + v / 4096) {
    const adhuc_i32 r = adhuc_isqrt(v);
    ASSERT_TRUE(std::int64_t(r) * r <= v && std::int64_t(r + 1) * (r + 1) > v) << v;
  }
  for (adhuc_i32 r = 0; r < 4096; ++r) {  // perfect squares and their neighbours
    ASSERT_EQ(adhuc_isqrt(r * r), r);
    if (r > 0) {
      ASSERT_EQ(adhuc_isqrt(r * r - 1), r - 1);
    }
  }
}

TEST(Icosahedron, TwentyUnitNormalsInAntipodalPairs) {
  const auto& n = icosahedronNormalsQ10();
  double maxNeighbourDot = -1;
  for (int b = 0; b < 20; ++b) {
    const double len = std::sqrt(double(n[b][0]) * n[b][0] + double(n[b][1]) * n[b][1] +
                                 double(n[b][2]) * n[b][2]);
    EXPECT_NEAR(len, 1024.0, 1.5) << b;
    if (b < 10) {
      for (int d = 0; d < 3; ++d) EXPECT_EQ(n[b + 10][d], -n[b][d]);
    }
    for (int c = 0; c < 20; ++c)
      if (c != b)
        maxNeighbourDot = std::max(
            maxNeighbourDot,
            (double(n[b][0]) * n[c][0] + double(n[b][1]) * n[c][1] + double(n[b][2]) * n[c][2]) /
                1024.0);
  }
  // Klaser's threshold is the cosine between neighbouring face normals.
  EXPECT_NEAR(maxNeighbourDot, neighbourThresholdQ10(), 2.0);
  EXPECT_EQ(neighbourThresholdQ10(), 763);  // round(1024 sqrt(5) / 3)
}

TEST(SupportDepth, EquationEightByHand) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // z_h = 3, s_z = 1: 2.9 and 3.4 are affiliated, 5.0 (background) and NaN are not.
  const std::vector<float> z{2.9f, 5.0f, 3.4f, nan};
  EXPECT_NEAR(supportDepth(z, 3.0, 1.0), (2.9 + 3.0 + 3.4 + 3.0) / 4.0, 1e-6);
  EXPECT_TRUE(depthAffiliated(2.5f, 3.0, 1.0));  // the edges belong (eq. 7's >= and <=)
  EXPECT_TRUE(depthAffiliated(3.5f, 3.0, 1.0));
  EXPECT_FALSE(depthAffiliated(0.0f, 3.0, 1.0));  // no reading
  EXPECT_THROW(supportDepth({}, 3.0, 1.0), InvalidArgument);
}

TEST(SupportDepth, PropositionOneHoldsForRandomRegionsAndDepths) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double zh = 0.5 + 7.5 * u(rng), sz = 2.0 * u(rng);
    const int tau = 1 + int(rng() % 9);
    std::vector<float> z(static_cast<std::size_t>(tau));
    for (auto& v : z) {
      const double k = u(rng);
      v = k < 0.1   ? std::numeric_limits<float>::quiet_NaN()
          : k < 0.2 ? 0.0f
          : k < 0.3 ? std::numeric_limits<float>::infinity()
          : k < 0.6 ? float(zh + sz * (u(rng) - 0.5))  // on the person
                    : float(10.0 * u(rng));            // anything: clutter, background
    }
    const double zs = supportDepth(z, zh, sz);
    ASSERT_GE(zs, zh - sz / 2.0 - 1e-9) << "trial " << trial;
    ASSERT_LE(zs, zh + sz / 2.0 + 1e-9) << "trial " << trial;
  }
}

TEST(AdaptiveSupport, EquationElevenScalesWithDepth) {
  const AdaptiveSupport s2 = adaptiveSupport(2.0, 5.0, 0.25, 3.0);
  EXPECT_DOUBLE_EQ(s2.sigmaPx, 20.0);  // sigma_0 sigma / z_s = 8 * 5 / 2
  EXPECT_DOUBLE_EQ(s2.deltaM, 1.0);    // 8 * 0.25 / 2
  EXPECT_EQ(s2.tauFrames, 15);         // tau_0 tau, not adapted
  const AdaptiveSupport s4 = adaptiveSupport(4.0, 5.0, 0.25, 3.0);
  EXPECT_DOUBLE_EQ(s2.sigmaPx / s4.sigmaPx, 2.0);
  AdaptiveSupportParameters fixed;
  fixed.fixedSupportDepthM = 3.0;
  EXPECT_DOUBLE_EQ(adaptiveSupport(2.0, 5.0, 0.25, 3.0, fixed).sigmaPx,
                   adaptiveSupport(4.0, 5.0, 0.25, 3.0, fixed).sigmaPx);
  EXPECT_THROW(adaptiveSupport(0.0, 5.0, 0.25, 3.0), InvalidArgument);
}

TEST(SaliencyResponse, StillSceneGivesNothingAndMotionGivesAResponse) {
  const GaborTaps g = GaborTaps::make(3.0);
  const GaussianTaps p = GaussianTaps::make(5.0);
  const int n = 2 * g.radius + 1;
  const std::vector<PassThroughWindow> windows(std::size_t(n),
                                               PassThroughWindow::around(2.0, 0.25));
  // A textured but still scene: exactly zero (the even taps sum to 0).
  const auto still =
      syntheticHistory(40, 30, n, [](int x, int y, int) { return (x * 13 + y * 7) % 200; });
  const auto r0 = saliencyResponseReference({still, g.radius, {0, 0, 40, 30}, windows, g, p, 128});
  for (const auto v : r0.pixels()) ASSERT_EQ(v, 0);
  // A blinking square: a response, peaked on the square.
  const auto blink = syntheticHistory(40, 30, n, [](int x, int y, int t) {
    return (x >= 15 && x < 25 && y >= 10 && y < 20 && (t / 3) % 2 == 0) ? 200 : 20;
  });
  const auto r1 = saliencyResponseReference({blink, g.radius, {0, 0, 40, 30}, windows, g, p, 128});
  EXPECT_GT(r1.at(20, 15), 0);
  EXPECT_GT(r1.at(20, 15), 10 * r1.at(2, 2));
}

TEST(SaliencyResponse, PassThroughMasksOtherDepths) {
  const GaborTaps g = GaborTaps::make(3.0);
  const GaussianTaps p = GaussianTaps::make(5.0);
  const int n = 2 * g.radius + 1;
  const auto blink =
      syntheticHistory(40, 30, n, [](int, int, int t) { return (t / 3) % 2 ? 200 : 0; });
  // The frames are at 2 m: a window at 4 m lets nothing through.
  const std::vector<PassThroughWindow> far(std::size_t(n), PassThroughWindow::around(4.0, 0.25));
  const auto r = saliencyResponseReference({blink, g.radius, {0, 0, 40, 30}, far, g, p, 128});
  for (const auto v : r.pixels()) ASSERT_EQ(v, 0);
  EXPECT_THROW(saliencyResponseReference({blink, 0, {0, 0, 40, 30}, far, g, p, 128}),
               InvalidArgument);  // frames before the history
}

TEST(LocalMaxima, APlateauGivesExactlyOneFeatureAtItsFirstPixel) {
  Image<std::int64_t> r(20, 20, 5);
  for (int y = 8; y < 11; ++y)
    for (int x = 6; x < 10; ++x) r.at(x, y) = 100;
  const Image<float> depth(20, 20, 2.0f);
  const auto flags =
      localMaximaReference({r, depth, {0, 0, 20, 20}, PassThroughWindow::around(2.0, 0.5), 50, 3});
  int count = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x)
      if (flags.at(x, y)) {
        ++count;
        EXPECT_EQ(x, 6);
        EXPECT_EQ(y, 8);
      }
  EXPECT_EQ(count, 1);
  // Off the person's surface: nothing.
  const auto none =
      localMaximaReference({r, depth, {0, 0, 20, 20}, PassThroughWindow::around(4.0, 0.5), 50, 3});
  for (const auto v : none.pixels()) EXPECT_EQ(v, 0);
}

TEST(Hog3d, AMovingEdgeVotesForItsSpaceTimeDirection) {
  // Bright left of a vertical edge that moves right one pixel per frame:
  // at the edge g = (negative x, 0, positive t), direction (-1, 0, 1)/sqrt 2.
  const auto h =
      syntheticHistory(64, 48, 20, [](int x, int, int t) { return x < 20 + t ? 200 : 50; });
  const std::vector<SupportRegion> s{{3, 15, 16, 8, 32, PassThroughWindow::around(2.0, 0.5)}};
  const auto row = hog3dBinningReference({h, s});
  std::array<std::int64_t, 20> total{};
  std::int64_t m = 0;
  for (int ch = 0; ch < 2; ++ch)
    for (int c = 0; c < ADHUC_HOG3D_CELLS; ++c) {
      const std::int64_t* v =
          &row.at(ch * ADHUC_HOG3D_CHANNEL_VALUES + c * ADHUC_HOG3D_CELL_VALUES, 0);
      for (int b = 0; b < 20; ++b) total[std::size_t(b)] += v[b];
      m += v[20];
    }
  EXPECT_GT(m, 0);
  const int best = int(std::max_element(total.begin(), total.end()) - total.begin());
  const auto& n = icosahedronNormalsQ10();
  int expected = 0;
  double bestDot = -1e9;
  for (int b = 0; b < 20; ++b) {
    const double d = -double(n[b][0]) + double(n[b][2]);
    if (d > bestDot) bestDot = d, expected = b;
  }
  EXPECT_EQ(best, expected);
  // eq. (12): each channel divided by its own count; depth-only leaves intensity zero.
  const auto d = normalizeDescriptor({&row.at(0, 0), std::size_t(ADHUC_HOG3D_ROW_VALUES)});
  ASSERT_EQ(d.size(), std::size_t(kDescriptorLength));
  const auto hd = syntheticHistory(
      64, 48, 20, [](int x, int, int t) { return x < 20 + t ? 200 : 50; }, false);
  const auto rowd = hog3dBinningReference({hd, s});
  const auto dd = normalizeDescriptor({&rowd.at(0, 0), std::size_t(ADHUC_HOG3D_ROW_VALUES)});
  for (int i = 0; i < kDescriptorLength / 2; ++i) ASSERT_EQ(dd[std::size_t(i)], 0.0f);
  for (int i = kDescriptorLength / 2; i < kDescriptorLength; ++i)
    ASSERT_EQ(dd[std::size_t(i)], d[std::size_t(i)]);
}

TEST(FrameHistory, AGapStartsAnewAndMissingFramesAreNamed) {
  FrameHistory h(5);
  auto frame = [](std::int64_t i) {
    ChannelFrame c;
    c.index = i;
    c.depthM = Image<float>(4, 4, 1.0f);
    c.depthCm = Image<std::uint16_t>(4, 4, 100);
    return c;
  };
  for (int i = 0; i < 7; ++i) h.push(frame(i));
  EXPECT_EQ(h.oldest(), 2);
  EXPECT_EQ(h.newest(), 6);
  const auto generation = h.generation();
  h.push(frame(9));  // frames 7 and 8 never came
  EXPECT_EQ(h.oldest(), 9);
  EXPECT_NE(h.generation(), generation);
  try {
    h.at(6);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("frame 6 is not held (frames 9-9)"), std::string::npos)
        << e.what();
  }
}

// ---- the stage on simulated scenes ---------------------------------------------

namespace {

struct SceneRun {
  std::int64_t ours = 0, oursInBox = 0, whole = 0, wholeOnPerson = 0, wholeInBox = 0;
  std::vector<features::Feature> features;
  std::vector<std::pair<double, double>> supportBounds;  // per feature: z_h -+ s_z/2
};

bool insideAnyBox(const std::vector<PersonTruth>& truth, int x, int y) {
  for (const auto& p : truth)
    if (x >= p.box.x && y >= p.box.y && x < p.box.x + p.box.width && y < p.box.y + p.box.height)
      return true;
  return false;
}

// One simulated scene through the localizer and tracker, and through one
// human-centred extractor per parameter set (the same frames and regions for
// each, so runs with different parameters compare like with like).
std::vector<SceneRun> runScenes(const sim::SimConfig& cfg, std::uint64_t seed, int frames,
                                bool whole,
                                const std::vector<features::HumanCenteredFeatures::Parameters>& fps,
                                bool depthOnly = false) {
  auto backend = fastestBackend();
  sim::SceneSimulator s(cfg, seed);
  localization::Localizer loc;
  tracking::Tracker tracker;
  std::vector<features::HumanCenteredFeatures> extractors(fps.begin(), fps.end());
  std::size_t keep = 1;
  for (const auto& e : extractors) keep = std::max(keep, std::size_t(e.latencyFrames() + 1));
  features::WholeFrameCuboidDetector cuboid;
  std::deque<std::pair<RgbdFrame, Image<std::int8_t>>> past;
  std::deque<std::vector<tracking::AffiliationRegion>> pastRegions;
  std::vector<SceneRun> runs(extractors.size());
  for (int n = 0; n < frames; ++n) {
    auto f = s.next();
    if (!f) break;
    if (depthOnly) f->color = Image<Rgb8>();
    const auto regions = tracker.update(*f, loc.localize(*f));
    past.emplace_back(*f, s.objectLabels());
    pastRegions.push_back(regions);
    if (past.size() > keep) {
      past.pop_front();
      pastRegions.pop_front();
    }
    for (std::size_t k = 0; k < extractors.size(); ++k) {
      // The frame the extractor's features belong to: its latency back.
      const auto lat = std::size_t(extractors[k].latencyFrames());
      const std::size_t at = past.size() > lat ? past.size() - 1 - lat : 0;
      const auto& then = past[at];
      SceneRun& run = runs[k];
      const auto feats = extractors[k].process(*backend, *f, regions);
      if (!feats.empty()) {
        EXPECT_EQ(feats.front().frame, then.first.index);
      }
      for (const auto& ft : feats) {
        ++run.ours;
        run.oursInBox += insideAnyBox(*then.first.truth, ft.x, ft.y);
        for (const auto& r : pastRegions[at])
          if (r.id == ft.person)
            run.supportBounds.emplace_back(r.center[2] - r.size[2] / 2,
                                           r.center[2] + r.size[2] / 2);
        run.features.push_back(ft);
      }
      if (whole && k == 0) {
        const auto wf = cuboid.process(*backend, *f);
        for (const auto& ft : wf) {
          ++run.whole;
          run.wholeInBox += insideAnyBox(*then.first.truth, ft.x, ft.y);
          run.wholeOnPerson += then.second.at(ft.x, ft.y) >= 0;
        }
      }
    }
  }
  return runs;
}

SceneRun runScene(const sim::SimConfig& cfg, std::uint64_t seed, int frames, bool whole,
                  features::HumanCenteredFeatures::Parameters fp = {}, bool depthOnly = false) {
  return runScenes(cfg, seed, frames, whole, {fp}, depthOnly).front();
}

}  // namespace

// Issue 5: on scenes with a TV, monitors, a moving robot and a moving
// camera, >= 98% of features inside a ground-truth person box, while a
// whole-frame cuboid detector puts a large share on the clutter.
TEST(HumanCenteredFeatures, NoBackgroundFeaturesWhereAWholeFrameDetectorFindsMany) {
  auto cfg = sim::SimConfig::preset("paper");  // TV, monitors, robot, camera pan + move
  cfg.rounds = 2;
  const SceneRun run = runScene(cfg, 1001, 150, true);
  ASSERT_GT(run.ours, 50);
  const double inBox = double(run.oursInBox) / double(run.ours);
  EXPECT_GE(inBox, 0.98) << run.oursInBox << " of " << run.ours;
  ASSERT_GT(run.whole, 50);
  const double wholeOffPerson = 1.0 - double(run.wholeOnPerson) / double(run.whole);
  EXPECT_GE(wholeOffPerson, 0.3) << "whole-frame: " << run.wholeOnPerson << " of " << run.whole
                                 << " on a person";
  std::cout << "[ measured ] human-centred: " << run.oursInBox << "/" << run.ours
            << " inside a person box; whole-frame cuboid: " << run.wholeInBox << "/" << run.whole
            << " inside a person box, " << run.wholeOnPerson << " on a person's pixels\n";
  // Proposition 1 on the real thing: every support depth inside its region.
  ASSERT_EQ(run.supportBounds.size(), run.features.size());
  for (std::size_t i = 0; i < run.features.size(); ++i) {
    EXPECT_GE(run.features[i].supportDepthM, run.supportBounds[i].first - 1e-6);
    EXPECT_LE(run.features[i].supportDepthM, run.supportBounds[i].second + 1e-6);
    EXPECT_EQ(run.features[i].descriptor.size(), std::size_t(kDescriptorLength));
  }
}

namespace {

// One player alone at a fixed depth, static camera, no clutter: the same
// body and motion at every depth (the simulator draws them from the seed).
sim::SimConfig alone(double depthM) {
  auto cfg = sim::SimConfig::preset("easy");
  cfg.players = 1;
  cfg.rounds = 2;
  cfg.minDepthM = depthM;
  cfg.maxDepthM = depthM + 1e-3;
  return cfg;
}

std::vector<double> meanDescriptor(const SceneRun& run) {
  std::vector<double> m(std::size_t(kDescriptorLength), 0.0);
  for (const auto& f : run.features)
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += f.descriptor[i];
  for (auto& v : m) v /= double(std::max<std::size_t>(run.features.size(), 1));
  return m;
}

double chiSquared(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] + b[i] > 0) d += (a[i] - b[i]) * (a[i] - b[i]) / (a[i] + b[i]);
  return d;
}

double meanSide(const SceneRun& run) {
  double s = 0;
  for (const auto& f : run.features) s += f.support.sigmaPx;
  return s / double(std::max<std::size_t>(run.features.size(), 1));
}

}  // namespace

// Issue 5: the same person at 2 m and 4 m gives support regions whose pixel
// size differs by the depth ratio, and descriptors closer to each other than
// with a fixed support size.
TEST(HumanCenteredFeatures, AdaptiveSupportFollowsDepthAndKeepsDescriptorsAlike) {
  features::HumanCenteredFeatures::Parameters adaptiveSupport, fixed;
  fixed.support.fixedSupportDepthM = 3.0;  // the same pixel size at both depths
  const auto nearRuns = runScenes(alone(2.0), 77, 160, false, {adaptiveSupport, fixed});
  const auto farRuns = runScenes(alone(4.0), 77, 160, false, {adaptiveSupport, fixed});
  const SceneRun &near = nearRuns[0], &nearFixed = nearRuns[1];
  const SceneRun &far = farRuns[0], &farFixed = farRuns[1];
  ASSERT_GT(near.features.size(), 20u);
  ASSERT_GT(far.features.size(), 20u);
  const double ratio = meanSide(near) / meanSide(far);
  EXPECT_NEAR(ratio, 2.0, 0.2) << "support side " << meanSide(near) << " px at 2 m, "
                               << meanSide(far) << " px at 4 m";
  const double adaptive = chiSquared(meanDescriptor(near), meanDescriptor(far));
  const double fixedSize = chiSquared(meanDescriptor(nearFixed), meanDescriptor(farFixed));
  std::cout << "[ measured ] support side ratio 2 m / 4 m: " << ratio
            << "; chi-squared distance of mean descriptors 2 m vs 4 m: adaptive " << adaptive
            << ", fixed size " << fixedSize << "\n";
  EXPECT_LT(adaptive, fixedSize);
}

TEST(HumanCenteredFeatures, DepthOnlyInputUsesDepthAlone) {
  auto cfg = sim::SimConfig::preset("easy");
  cfg.rounds = 1;
  const SceneRun run = runScene(cfg, 5, 90, false, {}, true);
  ASSERT_GT(run.ours, 0);
  for (const auto& f : run.features)
    for (int i = 0; i < kDescriptorLength / 2; ++i) ASSERT_EQ(f.descriptor[std::size_t(i)], 0.0f);
}

// ---- the whole-frame cuboid representation (the recognition baseline) -------

namespace {

// Depth-only frames, 3 m background; a square at 2 m oscillating sideways
// inside the person box (left half) and a patch flickering between 2.4 and
// 2.8 m outside it (right half) near the temporal filter's 0.2 cycles/frame.
RgbdFrame cuboidTestFrame(std::int64_t t) {
  RgbdFrame f;
  f.index = t;
  f.timestampS = double(t) / 30.0;
  f.camera.width = 160;
  f.camera.height = 120;
  f.camera.cx = 79.5;
  f.camera.cy = 59.5;
  f.depthM = Image<float>(160, 120, 3.0f);
  const int x0 = 25 + int(std::lround(8.0 * std::sin(double(t) * 0.7)));
  for (int y = 40; y < 70; ++y)
    for (int x = x0; x < x0 + 20; ++x) f.depthM.at(x, y) = 2.0f;
  for (int y = 50; y < 62; ++y)
    for (int x = 120; x < 132; ++x) f.depthM.at(x, y) = t % 4 < 2 ? 2.4f : 2.8f;
  return f;
}

// Runs `stage` over 60 frames make(t) with one person (id 7, at depthM) in
// the left half.
template <class Stage, class Make>
std::vector<features::Feature> runOnePerson(Stage& stage, Make make, float depthM = 2.0f) {
  auto backend = makeCpuReferenceBackend();
  tracking::AffiliationRegion person;
  person.id = 7;
  person.box = {0, 0, 80, 120};
  person.center = {0.0f, 0.0f, depthM};
  person.size = {0.6f, 1.7f, 0.5f};
  std::vector<features::Feature> out;
  for (std::int64_t t = 0; t < 60; ++t) {
    person.frame = t;
    for (auto& f : stage.process(*backend, make(t), {&person, 1})) out.push_back(std::move(f));
  }
  return out;
}

template <class Stage>
std::vector<features::Feature> runCuboids(Stage& stage) {
  return runOnePerson(stage, cuboidTestFrame);
}

}  // namespace

TEST(WholeFrameCuboidFeatures, FixedCuboidsGivenToThePersonWhoseBoxHoldsThem) {
  features::WholeFrameCuboidFeatures::Parameters p;
  p.detection.alpha = 1.0;
  features::WholeFrameCuboidFeatures stage(p);
  EXPECT_EQ(stage.latencyFrames(), 9);
  const auto found = runCuboids(stage);
  const Rect personBox{0, 0, 80, 120};
  ASSERT_GT(found.size(), 5u);
  EXPECT_GT(stage.unaffiliated(), 0) << "the flickering patch outside the box";
  for (const auto& f : found) {
    EXPECT_EQ(f.person, 7);
    EXPECT_TRUE(personBox.contains(f.x, f.y)) << f.x << "," << f.y;
    // Dollar's cuboid: 6 sigma = 30 pixels by 6 tau = 18 frames, at any depth.
    EXPECT_EQ(f.region.side, 30);
    EXPECT_EQ(f.region.frames, 18);
    EXPECT_EQ(f.region.firstFrame, f.frame - 9);
    EXPECT_EQ(f.descriptor.size(), std::size_t(kDescriptorLength));
    // Depth-only: the intensity half of the descriptor is empty.
    for (int i = 0; i < kDescriptorLength / 2; ++i) ASSERT_EQ(f.descriptor[std::size_t(i)], 0.0f);
  }
  // Deterministic: the same frames give the same features.
  features::PersonFeatures depthCuboid(features::Representation::DepthCuboid, {});
  const auto again = runCuboids(depthCuboid);
  ASSERT_EQ(again.size(), found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_EQ(again[i].x, found[i].x);
    EXPECT_EQ(again[i].frame, found[i].frame);
    EXPECT_EQ(again[i].descriptor, found[i].descriptor);
  }
}

// 4D-LST weighs both channels (eq. 6, alpha 0.5): it sees a change in depth
// alone and one in color alone, each cuboid only its own.
TEST(WholeFrameCuboidFeatures, FourDLstSeesColorAndDepthEachCuboidOnlyItsOwn) {
  auto frame = [](std::int64_t t) {
    RgbdFrame f = cuboidTestFrame(t);  // a square moving in depth, x 17-53, y 40-70
    f.color = Image<Rgb8>(160, 120, Rgb8{90, 90, 90});
    const std::uint8_t v = t % 4 < 2 ? 40 : 200;  // a patch flickering in color only
    for (int y = 90; y < 104; ++y)
      for (int x = 30; x < 44; ++x) f.color.at(x, y) = {v, v, v};
    return f;
  };
  auto count = [&](features::Representation r) {
    features::PersonFeatures stage(r, {});
    std::pair<int, int> found{0, 0};  // near the moving square, near the patch
    for (const auto& f : runOnePerson(stage, frame)) {
      EXPECT_EQ(f.person, 7);
      (f.y < 80 ? found.first : found.second) += 1;
    }
    return found;
  };
  const auto lst = count(features::Representation::ColorDepth4dLst);
  const auto depth = count(features::Representation::DepthCuboid);
  const auto color = count(features::Representation::ColorCuboid);
  EXPECT_GT(lst.first, 0);
  EXPECT_GT(lst.second, 0);
  EXPECT_GT(depth.first, 0);
  EXPECT_EQ(depth.second, 0);
  EXPECT_EQ(color.first, 0);
  EXPECT_GT(color.second, 0);
  EXPECT_TRUE(features::representationNeedsColor(features::Representation::ColorDepth4dLst));
  EXPECT_EQ(features::representationNamed("4d-lst"), features::Representation::ColorDepth4dLst);
}

// DSTIP: no response where the depth flips to no reading (their noise), and
// each support sized after detection from the nearest depth at the point.
TEST(DstipFeatures, FlippingDepthIsSuppressedAndSupportsSizeFromThePointsDepth) {
  auto frame = [](std::int64_t t, float nearM) {
    RgbdFrame f = cuboidTestFrame(t);  // a square moving in depth, y 40-70
    for (float& z : f.depthM.pixels()) z = z == 2.0f ? nearM : z == 3.0f ? nearM + 1.0f : z;
    for (int y = 90; y < 104; ++y)  // a patch with a reading every other pair of frames
      for (int x = 30; x < 44; ++x) f.depthM.at(x, y) = t % 4 < 2 ? 0.0f : nearM + 0.5f;
    return f;
  };
  auto run = [&](features::Representation r, float nearM) {
    features::PersonFeatures stage(r, {});
    return runOnePerson(
        stage, [&](std::int64_t t) { return frame(t, nearM); }, nearM);
  };
  auto onPatch = [](const std::vector<features::Feature>& fs) {
    return std::count_if(fs.begin(), fs.end(), [](const auto& f) { return f.y >= 80; });
  };
  // The depth cuboid fires on the flipping patch; DSTIP does not.
  EXPECT_GT(onPatch(run(features::Representation::DepthCuboid, 2.0f)), 0);
  const auto near = run(features::Representation::Dstip, 2.0f);
  const auto far = run(features::Representation::Dstip, 4.0f);
  EXPECT_EQ(onPatch(near), 0);
  EXPECT_EQ(onPatch(far), 0);
  ASSERT_FALSE(near.empty());
  ASSERT_FALSE(far.empty());
  auto meanSide = [](const std::vector<features::Feature>& fs) {
    double sum = 0;
    for (const auto& f : fs) {
      EXPECT_EQ(f.person, 7);
      // The nearest reading at the point over the last tau = 3 frames: the
      // square or the wall behind it.
      EXPECT_TRUE(f.supportDepthM == fs.front().supportDepthM ||
                  f.supportDepthM == fs.front().supportDepthM + 1.0 ||
                  f.supportDepthM == fs.front().supportDepthM - 1.0)
          << f.supportDepthM;
      // eq. (11) at that depth: sigma_0 sigma / z_s pixels, tau_0 tau frames.
      EXPECT_EQ(f.region.side, int(std::lround(8.0 * 5.0 / f.supportDepthM)));
      EXPECT_EQ(f.region.frames, 15);
      EXPECT_EQ(f.descriptor.size(), std::size_t(kDescriptorLength));
      sum += f.region.side;
    }
    return sum / double(fs.size());
  };
  const double ratio = meanSide(near) / meanSide(far);
  EXPECT_GT(ratio, 1.4) << "supports at 2 m are larger than at 4 m";
  EXPECT_EQ(features::representationNamed("dstip"), features::Representation::Dstip);
  EXPECT_FALSE(features::representationNeedsColor(features::Representation::Dstip));
}

TEST(Representation, NamesAndColorCuboidsRefuseDepthOnlyInput) {
  for (const auto r : {features::Representation::AdHuC, features::Representation::DepthCuboid,
                       features::Representation::ColorCuboid})
    EXPECT_EQ(features::representationNamed(features::representationName(r)), r);
  try {
    features::representationNamed("harris");
    ADD_FAILURE() << "accepted an unknown representation";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("depth-cuboid"), std::string::npos) << e.what();
  }
  features::PersonFeatures colorCuboid(features::Representation::ColorCuboid, {});
  EXPECT_THROW(runCuboids(colorCuboid), InvalidArgument);
}
