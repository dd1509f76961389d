// Laptev's Harris3D (include/adhuc/features/harris3d.hpp) on constructed
// sequences whose space-time corners are known: a square that turns round, a
// patch that appears and vanishes, and still scenes that have none; and
// DLMC-STIP (dlmc_stip.hpp), its color points put into depth layers.
#include <gtest/gtest.h>

#include <cmath>

#include "adhuc/backend.hpp"
#include "adhuc/features/dlmc_stip.hpp"
#include "adhuc/features/harris3d.hpp"
#include "adhuc/features/representation.hpp"
#include "adhuc/kernel_abi.h"

using namespace adhuc;
using features::Feature;

namespace {

RgbdFrame blankFrame(std::int64_t t, int w = 160, int h = 120) {
  RgbdFrame f;
  f.index = t;
  f.timestampS = double(t) / 30.0;
  f.camera.width = w;
  f.camera.height = h;
  f.camera.cx = (w - 1) / 2.0;
  f.camera.cy = (h - 1) / 2.0;
  f.depthM = Image<float>(w, h, 3.0f);
  return f;
}

void square(RgbdFrame& f, int x0, int y0, int side, float depthM) {
  for (int y = y0; y < y0 + side; ++y)
    for (int x = x0; x < x0 + side; ++x) f.depthM.at(x, y) = depthM;
}

template <class Make>
std::vector<Feature> detect(features::Harris3dDetector& d, int frames, Make make) {
  std::vector<Feature> out;
  for (std::int64_t t = 0; t < frames; ++t)
    for (auto& f : d.process(saliency::makeChannelFrame(make(t)))) out.push_back(f);
  return out;
}

// A 20-pixel square at 2 m moving right one pixel a frame, turning back at
// frame 30: the left of the square's x at frame t.
int turningX(std::int64_t t) { return 50 + int(t <= 30 ? t : 60 - t); }

double nearestCorner(int x0, int y0, int side, int x, int y) {
  double best = 1e9;
  for (int cx : {x0, x0 + side - 1})
    for (int cy : {y0, y0 + side - 1}) best = std::min(best, std::hypot(x - cx, y - cy));
  return best;
}

}  // namespace

TEST(Harris3dDetector, ScalesAndLatencyAreLaptevs) {
  features::Harris3dDetector d;
  EXPECT_EQ(d.parameters().sigmaSq, 4.0);
  EXPECT_EQ(d.parameters().tauSq, 2.0);
  EXPECT_EQ(d.parameters().k, 0.005);
  // L: radius ceil(3 sqrt 2) = 5; d/dt: 1; mu: ceil(3 sqrt 4) = 6; maxima: 1.
  EXPECT_EQ(d.latencyFrames(), 13);
}

TEST(Harris3dDetector, StillScenesAndConstantMotionHaveNoInterestPoints) {
  features::Harris3dDetector still;
  EXPECT_TRUE(detect(still, 40, [](std::int64_t t) {
                auto f = blankFrame(t);
                square(f, 50, 40, 20, 2.0f);
                return f;
              }).empty());
  // A corner moving at constant velocity is a line in space-time (mu has rank
  // 2): not a space-time corner (Laptev 2005, sec. 2).
  features::Harris3dDetector moving;
  EXPECT_TRUE(detect(moving, 28, [](std::int64_t t) {
                auto f = blankFrame(t);
                square(f, turningX(t), 40, 20, 2.0f);
                return f;
              }).empty());
}

TEST(Harris3dDetector, ASquareThatTurnsBackGivesItsCornersWhenItTurns) {
  features::Harris3dDetector d;
  const auto found = detect(d, 60, [](std::int64_t t) {
    auto f = blankFrame(t);
    square(f, turningX(t), 40, 20, 2.0f);
    return f;
  });
  ASSERT_GE(found.size(), 2u);
  for (const Feature& f : found) {
    EXPECT_LE(std::abs(f.frame - 30), 4) << f.x << "," << f.y << " t " << f.frame;
    EXPECT_LE(nearestCorner(turningX(f.frame), 40, 20, f.x, f.y), 6.0)
        << f.x << "," << f.y << " t " << f.frame;
    EXPECT_GT(f.response, 0);
    EXPECT_EQ(f.person, -1);
  }
}

TEST(Harris3dDetector, APatchGivesItsCornersWhenItAppearsAndVanishes) {
  auto make = [](std::int64_t t) {
    auto f = blankFrame(t);
    if (t >= 20 && t < 40) square(f, 70, 50, 16, 2.5f);
    return f;
  };
  features::Harris3dDetector d;
  const auto found = detect(d, 60, make);
  int atAppearance = 0, atVanishing = 0;
  for (const Feature& f : found) {
    EXPECT_LE(nearestCorner(70, 50, 16, f.x, f.y), 6.0) << f.x << "," << f.y << " t " << f.frame;
    const bool appear = std::abs(f.frame - 20) <= 3, vanish = std::abs(f.frame - 40) <= 3;
    EXPECT_TRUE(appear || vanish) << "t " << f.frame;
    atAppearance += appear, atVanishing += vanish;
  }
  EXPECT_GE(atAppearance, 4);  // all four corners
  EXPECT_GE(atVanishing, 4);
  // The strength the threshold's documentation quotes: H = 1.2e-11 at the
  // corners of a 50 cm step appearing (response in units of 1e-12).
  std::int64_t strongest = 0;
  for (const Feature& f : found) strongest = std::max(strongest, f.response);
  EXPECT_GE(strongest, 11);
  EXPECT_LE(strongest, 13);
  // Luma sees the same when the patch is a bright one.
  features::Harris3dParameters luma;
  luma.depth = false;
  features::Harris3dDetector color(luma);
  const auto lit = detect(color, 60, [&](std::int64_t t) {
    auto f = blankFrame(t);
    f.color = Image<Rgb8>(160, 120, Rgb8{40, 40, 40});
    if (t >= 20 && t < 40)
      for (int y = 50; y < 66; ++y)
        for (int x = 70; x < 86; ++x) f.color.at(x, y) = {230, 230, 230};
    return f;
  });
  EXPECT_GE(lit.size(), 8u);
  for (const Feature& f : lit) EXPECT_LE(nearestCorner(70, 50, 16, f.x, f.y), 6.0);
  // And refuses depth-only frames.
  features::Harris3dDetector colorOnDepth(luma);
  EXPECT_THROW(colorOnDepth.process(saliency::makeChannelFrame(blankFrame(0))), InvalidArgument);
}

TEST(Harris3dDetector, AGapInTheFramesStartsAnew) {
  auto make = [](std::int64_t t) {
    auto f = blankFrame(t);
    if (t >= 20 && t < 40) square(f, 70, 50, 16, 2.5f);
    return f;
  };
  features::Harris3dDetector d;
  std::vector<Feature> found;
  for (std::int64_t t = 0; t < 60; ++t) {
    if (t == 10) continue;  // a dropped frame: nothing mixes frames across it
    for (auto& f : d.process(saliency::makeChannelFrame(make(t)))) found.push_back(f);
  }
  // Frames 11.. are a fresh run: its first maximum can be at frame 11 + 14,
  // past the appearance at 20; the vanishing at 40 is found as before.
  ASSERT_FALSE(found.empty());
  for (const Feature& f : found) EXPECT_LE(std::abs(f.frame - 40), 3) << f.frame;
}

TEST(Harris3dFeatures, VolumesOfLaptevsSizeGivenToThePersonWhoseBoxHoldsThem) {
  // A square turning back inside the person's box, a patch appearing outside.
  auto make = [](std::int64_t t) {
    auto f = blankFrame(t);
    square(f, 10 + int(t <= 30 ? t : 60 - t), 40, 20, 2.0f);
    if (t >= 20 && t < 40) square(f, 120, 50, 16, 2.5f);
    return f;
  };
  auto run = [&](auto& stage) {
    auto backend = makeCpuReferenceBackend();
    tracking::AffiliationRegion person;
    person.id = 7;
    person.box = {0, 0, 80, 120};
    person.center = {0.0f, 0.0f, 2.0f};
    person.size = {0.6f, 1.7f, 0.5f};
    std::vector<Feature> out;
    for (std::int64_t t = 0; t < 60; ++t) {
      person.frame = t;
      for (auto& f : stage.process(*backend, make(t), {&person, 1})) out.push_back(std::move(f));
    }
    return out;
  };
  features::Harris3dFeatures stage({});
  EXPECT_EQ(stage.latencyFrames(), 13);
  const auto found = run(stage);
  ASSERT_GE(found.size(), 2u);
  EXPECT_GT(stage.unaffiliated(), 0) << "the patch outside the box";
  for (const Feature& f : found) {
    EXPECT_EQ(f.person, 7);
    EXPECT_LT(f.x, 80);
    // Laptev et al. 2008: 18 sigma_l = 36 pixels by 8 tau_l = 11 frames.
    EXPECT_EQ(f.region.side, 36);
    EXPECT_EQ(f.region.frames, 11);
    EXPECT_EQ(f.region.firstFrame, f.frame - 5);
    EXPECT_TRUE(f.zM == 2.0f || f.zM == 3.0f) << f.zM;  // on the square's edge
    ASSERT_EQ(f.descriptor.size(), std::size_t(description::kDescriptorLength));
    for (int i = 0; i < description::kDescriptorLength / 2; ++i)
      ASSERT_EQ(f.descriptor[std::size_t(i)], 0.0f);  // depth only: no intensity half
    float sum = 0;
    for (float v : f.descriptor) sum += v;
    EXPECT_GT(sum, 0.0f);
  }
  // Deterministic, and the same through the representation.
  features::PersonFeatures again(features::Representation::DepthHarris3D, {});
  EXPECT_EQ(again.latencyFrames(), 13);
  const auto second = run(again);
  ASSERT_EQ(second.size(), found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_EQ(second[i].x, found[i].x);
    EXPECT_EQ(second[i].y, found[i].y);
    EXPECT_EQ(second[i].frame, found[i].frame);
    EXPECT_EQ(second[i].descriptor, found[i].descriptor);
  }
  for (const auto r :
       {features::Representation::DepthHarris3D, features::Representation::ColorHarris3D})
    EXPECT_EQ(features::representationNamed(features::representationName(r)), r);
  EXPECT_TRUE(features::representationNeedsColor(features::Representation::ColorHarris3D));
  EXPECT_FALSE(features::representationNeedsColor(features::Representation::DepthHarris3D));
}

TEST(DlmcStipFeatures, LayersSplitTheSensorsRangeIntoEight) {
  features::DlmcStipFeatures d({});
  EXPECT_EQ(d.parameters().layers, 8);
  EXPECT_FALSE(d.parameters().harris.detection.depth) << "color STIPs";
  // 0.5 to 8 m in slabs of 0.9375 m.
  EXPECT_EQ(d.layerOf(0.5), 0);
  EXPECT_EQ(d.layerOf(1.4), 0);
  EXPECT_EQ(d.layerOf(1.4375), 1);
  EXPECT_EQ(d.layerOf(2.0), 1);
  EXPECT_EQ(d.layerOf(5.0), 4);
  EXPECT_EQ(d.layerOf(7.99), 7);
  EXPECT_EQ(d.layerOf(8.0), 7);  // the far end, and past it, in the last
  EXPECT_EQ(d.layerOf(30.0), 7);
  EXPECT_EQ(d.layerOf(0.3), 0);   // nearer than the range: the first
  EXPECT_EQ(d.layerOf(0.0), -1);  // no reading
  EXPECT_EQ(d.layerOf(std::nan("")), -1);
  EXPECT_EQ(d.layerOf(INFINITY), -1);
  features::DlmcStipFeatures::Parameters bad;
  bad.layers = 0;
  EXPECT_THROW(features::DlmcStipFeatures{bad}, InvalidArgument);
  bad = {};
  bad.farM = bad.nearM;
  EXPECT_THROW(features::DlmcStipFeatures{bad}, InvalidArgument);
  EXPECT_EQ(features::histogramChannels(features::Representation::DlmcStip), 8);
  EXPECT_EQ(features::histogramChannels(features::Representation::ColorHarris3D), 1);
  EXPECT_TRUE(features::representationNeedsColor(features::Representation::DlmcStip));
  EXPECT_EQ(features::representationNamed("dlmc-stip"), features::Representation::DlmcStip);
}

// Two people, at 2 m (left half) and 5 m (right half), each with a bright
// patch that appears and vanishes: Color-Harris3D's points, each in its
// person's depth layer (1 and 4), taken from the reading at the point or,
// where there is none, from the person's depth.
TEST(DlmcStipFeatures, ColorHarris3dPointsInTheDepthLayerOfTheirReading) {
  auto make = [](std::int64_t t, bool rightHasDepth) {
    auto f = blankFrame(t);
    f.color = Image<Rgb8>(160, 120, Rgb8{40, 40, 40});
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) f.depthM.at(x, y) = x < 80 ? 2.0f : rightHasDepth ? 5.0f : 0.0f;
    if (t >= 20 && t < 40)
      for (int y = 50; y < 66; ++y)
        for (int x : {30, 110})
          for (int dx = 0; dx < 16; ++dx) f.color.at(x + dx, y) = {230, 230, 230};
    return f;
  };
  auto run = [&](auto& stage, bool rightHasDepth) {
    auto backend = makeCpuReferenceBackend();
    tracking::AffiliationRegion people[2];
    people[0].id = 3, people[0].box = {0, 0, 80, 120}, people[0].center = {-0.5f, 0.0f, 2.0f};
    people[1].id = 4, people[1].box = {80, 0, 80, 120}, people[1].center = {1.2f, 0.0f, 5.0f};
    std::vector<Feature> out;
    for (std::int64_t t = 0; t < 60; ++t) {
      for (auto& p : people) p.frame = t;
      for (auto& f : stage.process(*backend, make(t, rightHasDepth), people))
        out.push_back(std::move(f));
    }
    return out;
  };
  for (const bool rightHasDepth : {true, false}) {
    SCOPED_TRACE(rightHasDepth ? "readings everywhere" : "no reading on the right");
    features::PersonFeatures dlmc(features::Representation::DlmcStip, {});
    features::PersonFeatures harris(features::Representation::ColorHarris3D, {});
    const auto found = run(dlmc, rightHasDepth);
    const auto plain = run(harris, rightHasDepth);
    int left = 0, right = 0;
    for (const Feature& f : found) {
      EXPECT_EQ(f.person, f.x < 80 ? 3 : 4);
      EXPECT_EQ(f.channel, f.x < 80 ? 1 : 4) << f.x << "," << f.y << " t " << f.frame;
      (f.x < 80 ? left : right) += 1;
    }
    EXPECT_GE(left, 4);  // a patch's corners where it appears and where it vanishes
    EXPECT_GE(right, 4);
    // The points and descriptors are Color-Harris3D's; only the channel is new.
    ASSERT_EQ(found.size(), plain.size());
    for (std::size_t i = 0; i < found.size(); ++i) {
      EXPECT_EQ(plain[i].channel, 0);
      EXPECT_EQ(found[i].x, plain[i].x);
      EXPECT_EQ(found[i].y, plain[i].y);
      EXPECT_EQ(found[i].frame, plain[i].frame);
      EXPECT_EQ(found[i].descriptor, plain[i].descriptor);
    }
  }
}
