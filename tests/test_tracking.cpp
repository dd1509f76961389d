// Tracking (METHOD.md sec. 2): the assignment solver, online boosting, the
// tracker's identities through crossings and occlusions, and the metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <set>

#include "adhuc/evaluation/tracking_metrics.hpp"
#include "adhuc/tracking/online_boosting.hpp"
#include "adhuc/tracking/tracker.hpp"

using namespace adhuc;
using namespace adhuc::tracking;
using adhuc::localization::Candidate;
using adhuc::localization::LocalizationResult;

TEST(AssignMinCost, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 10);
  const double forbidden = 1e6;
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + int(rng() % 5), cols = 1 + int(rng() % 5);
    auto c =
        std::vector<std::vector<double>>(std::size_t(rows), std::vector<double>(std::size_t(cols)));
    for (auto& r : c)
      for (auto& v : r) v = rng() % 4 == 0 ? forbidden : u(rng);
    const auto a = assignMinCost(c, forbidden);
    ASSERT_EQ(a.size(), std::size_t(rows));
    // Brute force over permutations of columns: most pairs first, then least cost.
    std::vector<int> perm(std::size_t(std::max(rows, cols)));
    std::iota(perm.begin(), perm.end(), 0);
    int bestPairs = -1;
    double bestCost = 0;
    do {
      int pairs = 0;
      double cost = 0;
      for (int r = 0; r < rows; ++r) {
        const int col = perm[std::size_t(r)];
        if (col < cols && c[std::size_t(r)][std::size_t(col)] < forbidden)
          ++pairs, cost += c[std::size_t(r)][std::size_t(col)];
      }
      if (pairs > bestPairs || (pairs == bestPairs && cost < bestCost - 1e-9))
        bestPairs = pairs, bestCost = cost;
    } while (std::next_permutation(perm.begin(), perm.end()));
    int pairs = 0;
    double cost = 0;
    std::vector<char> used(std::size_t(cols), 0);
    for (int r = 0; r < rows; ++r) {
      const int col = a[std::size_t(r)];
      if (col < 0) continue;
      ASSERT_LT(col, cols);
      ASSERT_FALSE(used[std::size_t(col)]) << "column assigned twice";
      used[std::size_t(col)] = 1;
      ASSERT_LT(c[std::size_t(r)][std::size_t(col)], forbidden);
      ++pairs, cost += c[std::size_t(r)][std::size_t(col)];
    }
    EXPECT_EQ(pairs, bestPairs) << "trial " << trial;
    EXPECT_NEAR(cost, bestCost, 1e-9) << "trial " << trial;
  }
  EXPECT_TRUE(assignMinCost({}, forbidden).empty());
}

TEST(OnlineBoosting, LearnsToTellTwoAppearancesApartAndIsDeterministic) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 0.05f);
  auto sample = [&](bool a) {
    std::vector<float> x(10);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = noise(rng);
    x[3] += a ? 0.8f : 0.2f;  // only two features carry the difference
    x[7] += a ? 0.1f : 0.6f;
    return x;
  };
  OnlineBoostedClassifier m(10), m2(10);
  EXPECT_FALSE(m.trained());
  EXPECT_EQ(m.confidence(sample(true)), 0.0f);
  std::vector<std::pair<std::vector<float>, bool>> seen;
  for (int i = 0; i < 60; ++i) seen.push_back({sample(i % 2 == 0), i % 2 == 0});
  for (const auto& [x, y] : seen) m.update(x, y), m2.update(x, y);
  int right = 0;
  for (int i = 0; i < 200; ++i) {
    const bool a = i % 2 == 0;
    const auto x = sample(a);
    const float c = m.confidence(x);
    right += (c > 0) == a;
    EXPECT_EQ(c, m2.confidence(x));
  }
  EXPECT_GE(right, 196);
  EXPECT_THROW(m.update(std::vector<float>(3), true), InvalidArgument);
}

namespace {

// A frame and a hand-made localization: one candidate per person at (x, z),
// colored `rgb` so that appearance can tell them apart.
struct Scene {
  RgbdFrame frame;
  LocalizationResult loc;
};

Scene makeScene(std::int64_t index,
                const std::vector<std::pair<std::array<float, 2>, Rgb8>>& people) {
  Scene s;
  s.frame.index = index;
  s.frame.color = Image<Rgb8>(64, 48, Rgb8{0, 0, 0});
  s.frame.depthM = Image<float>(64, 48, 0.0f);
  s.loc.cloud.width = 64, s.loc.cloud.height = 48, s.loc.cloud.step = 1;
  s.loc.cloud.points.assign(64 * 48, {0, 0, 0});
  int col = 0;
  for (const auto& [p, rgb] : people) {
    Candidate c;
    for (int v = 4; v < 44; ++v)
      for (int u = col; u < col + 6; ++u) {
        const int i = v * 64 + u;
        s.loc.cloud.points[std::size_t(i)] = {p[0], 1.0f - 0.04f * float(v), p[1]};
        s.frame.color.at(u, v) = rgb;
        c.points.push_back(i);
      }
    col += 8;
    c.centroid = {p[0], 0.0f, p[1]};
    c.min = {p[0] - 0.2f, -0.8f, p[1] - 0.1f};
    c.max = {p[0] + 0.2f, 0.9f, p[1] + 0.1f};
    c.topHeightM = 1.7f, c.widthM = 0.4f;
    c.box = {col, 4, 6, 40};
    s.loc.people.push_back(std::move(c));
  }
  return s;
}

const Rgb8 kRed{200, 30, 30}, kBlue{30, 30, 200};

}  // namespace

TEST(Tracker, KeepsIdentitiesWhenTwoPeopleCross) {
  Tracker t;
  std::map<int, int> idOfRed;  // frame -> id
  std::set<int> redIds, blueIds;
  for (int f = 0; f < 90; ++f) {
    // Red walks left to right, blue right to left, 0.2 m apart in depth at the crossing.
    const float x = -1.5f + 3.0f * float(f) / 89.0f;
    Scene s = makeScene(f, {{{x, 3.0f}, kRed}, {{-x, 3.2f}, kBlue}});
    const auto regions = t.update(s.frame, s.loc);
    if (f < t.parameters().confirmFrames - 1) {
      EXPECT_TRUE(regions.empty()) << "a new person is reported after confirmFrames hits";
      continue;
    }
    ASSERT_EQ(regions.size(), 2u) << "frame " << f;
    for (const auto& r : regions)
      (s.loc.people[std::size_t(r.candidate)].centroid[2] < 3.1f ? redIds : blueIds).insert(r.id);
  }
  EXPECT_EQ(redIds.size(), 1u);
  EXPECT_EQ(blueIds.size(), 1u);
  EXPECT_NE(*redIds.begin(), *blueIds.begin());
}

TEST(Tracker, ReidentifiesAPersonAfterAShortOcclusionAndDropsFlickers) {
  Tracker t;
  int idBefore = -1, idAfter = -1;
  for (int f = 0; f < 80; ++f) {
    std::vector<std::pair<std::array<float, 2>, Rgb8>> people{{{-1.0f, 3.0f}, kBlue}};
    const bool hidden = f >= 30 && f < 50;  // 20 frames behind something
    if (!hidden) people.push_back({{0.5f + 0.01f * float(f - 30), 3.0f}, kRed});
    if (f == 60) people.push_back({{2.0f, 5.0f}, Rgb8{0, 200, 0}});  // a one-frame false candidate
    Scene s = makeScene(f, people);
    const auto regions = t.update(s.frame, s.loc);
    for (const auto& r : regions) {
      const auto& c = s.loc.people[std::size_t(r.candidate)];
      EXPECT_LT(c.centroid[2], 4.0f) << "the flicker is never reported";
      if (c.centroid[0] > 0) (f < 30 ? idBefore : idAfter) = r.id;
    }
  }
  ASSERT_GT(idBefore, 0);
  EXPECT_EQ(idAfter, idBefore);
  EXPECT_EQ(t.counts().reidentified, 1);
  EXPECT_EQ(t.counts().births, 2);
}

// Something seen inside a nearer person's box, behind them (the room or
// furniture through the gaps of a body), starts no track with
// hiddenBirthDepthM; beside the person at their depth, or reaching out of
// their box, it does, and without the parameter everything does.
TEST(Tracker, NoTrackIsBornInsideTheBoxOfANearerPerson) {
  auto reported = [](float hiddenBirthDepthM, float thingZ, Rect thingBox) {
    Tracker::Parameters p;
    p.hiddenBirthDepthM = hiddenBirthDepthM;
    Tracker t(p);
    bool thingReported = false, personReported = false;
    for (int f = 0; f < 30; ++f) {
      std::vector<std::pair<std::array<float, 2>, Rgb8>> people{{{0.0f, 3.0f}, kRed}};
      if (f >= 10) people.push_back({{0.6f, thingZ}, kBlue});
      Scene s = makeScene(f, people);
      s.loc.people[0].box = {0, 0, 40, 48};
      if (f >= 10) s.loc.people[1].box = thingBox;
      for (const auto& r : t.update(s.frame, s.loc))
        (r.candidate == 0 ? personReported : thingReported) = true;
    }
    EXPECT_TRUE(personReported);
    return thingReported;
  };
  const Rect inside{30, 10, 6, 30}, reachingOut{36, 10, 8, 30};
  EXPECT_FALSE(reported(0.5f, 3.8f, inside));
  EXPECT_TRUE(reported(0.0f, 3.8f, inside));       // off
  EXPECT_TRUE(reported(0.5f, 3.3f, inside));       // 0.3 m behind: not hidden
  EXPECT_TRUE(reported(0.5f, 3.8f, reachingOut));  // part of it outside the box
  EXPECT_TRUE(reported(0.5f, 2.4f, inside));       // in front of the person
}

// birthHogMargin asks a new track's confirming frames together for more HOG
// evidence than the rejector asks of one frame: a thing scoring just above
// the threshold in every frame is never born; a person scoring well, even
// with a weak frame among the five, is; candidates HOG did not judge are
// neutral; with a confirmation of one frame it does not apply; 0 turns it off.
TEST(Tracker, ABirthNeedsTheMeanHogMarginOfItsConfirmingFrames) {
  auto firstReport = [](float birthHogMargin, const std::vector<std::optional<float>>& margins,
                        int confirmFrames = 5) {
    Tracker::Parameters p;
    p.birthHogMargin = birthHogMargin;
    p.confirmFrames = confirmFrames;
    Tracker t(p);
    for (int f = 0; f < int(margins.size()); ++f) {
      Scene s = makeScene(f, {{{0.0f, 3.0f}, kRed}});
      s.loc.people[0].hogMargin = margins[std::size_t(f)];
      if (!t.update(s.frame, s.loc).empty()) return f;
    }
    return -1;
  };
  using M = std::vector<std::optional<float>>;
  const M weak(30, 0.3f), strong(30, 2.0f), unjudged(30, std::nullopt);
  EXPECT_EQ(firstReport(1.0f, weak), -1);
  EXPECT_EQ(firstReport(0.0f, weak), 4);  // off: the fifth hit, as without it
  EXPECT_EQ(firstReport(1.0f, strong), 4);
  EXPECT_EQ(firstReport(1.0f, unjudged), 4);
  EXPECT_EQ(firstReport(1.0f, weak, 1), 0);  // one frame: the rejector's judgement alone
  M oneWeak = strong;
  oneWeak[2] = 0.1f;  // mean of 2, 2, 0.1, 2, 2 = 1.62
  EXPECT_EQ(firstReport(1.0f, oneWeak), 4);
  // Weak at first, then scoring well: born once the last five frames hold
  // enough (frames 3-7: 0.3, 0.3, 2, 2, 2, mean 1.32).
  M late = weak;
  for (std::size_t f = 5; f < late.size(); ++f) late[f] = 2.0f;
  EXPECT_EQ(firstReport(1.0f, late), 7);
}

TEST(Tracker, EmptyFramesAndDepthOnlyFramesAreFine) {
  Tracker t;
  Scene empty = makeScene(0, {});
  EXPECT_TRUE(t.update(empty.frame, empty.loc).empty());
  const int confirm = t.parameters().confirmFrames;
  for (int f = 1; f < confirm + 3; ++f) {
    Scene s = makeScene(f, {{{0.0f, 2.0f}, kRed}});
    s.frame.color = {};  // depth only: shape features only
    const auto r = t.update(s.frame, s.loc);
    if (f >= confirm) {
      ASSERT_EQ(r.size(), 1u);
    }
  }
  EXPECT_EQ(int(appearanceFeatures(empty.frame, empty.loc.cloud, Candidate{}).size()),
            kAppearanceFeatures);
}

namespace {

PersonTruth truth(int id, double x, double z, double visible = 1.0) {
  PersonTruth t;
  t.id = id;
  t.center = {x, 0.0, z};
  t.box = {int(100 + x * 100), 50, 60, 200};
  t.visible = visible;
  return t;
}

AffiliationRegion report(int id, double x, double z) {
  AffiliationRegion r;
  r.id = id;
  r.centroid = {float(x), 0.0f, float(z)};
  r.box = {int(400 + x * 100), 300, 10, 10};  // boxes never overlap: centres decide
  return r;
}

}  // namespace

TEST(TrackingMetrics, PerfectTrackingScoresOne) {
  evaluation::TrackingEvaluator e;
  for (int f = 0; f < 10; ++f)
    e.addFrame({truth(1, 0, 3), truth(2, 1, 3)}, {report(7, 0.1, 3), report(9, 1, 3.2)});
  const auto m = e.result();
  EXPECT_EQ(m.tp, 20);
  EXPECT_EQ(m.fp + m.fn + m.idSwitches, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.idf1, 1.0);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
}

TEST(TrackingMetrics, CountsSwitchesMissesFalseReportsAndDontCares) {
  evaluation::TrackingEvaluator e;
  // 10 frames: person 1's report changes id at frame 5 (one switch);
  // frame 3 misses person 1; a false report at 2 m from everyone each frame;
  // person 2 is 30% visible (don't care) and reported: neither right nor wrong.
  for (int f = 0; f < 10; ++f) {
    std::vector<AffiliationRegion> r{report(f < 5 ? 1 : 2, 0, 3), report(5, 3, 5), report(6, 1, 4)};
    if (f == 3) r.erase(r.begin());
    e.addFrame({truth(1, 0, 3), truth(2, 1, 4, 0.3)}, r);
  }
  const auto m = e.result();
  EXPECT_EQ(m.truths, 10);
  EXPECT_EQ(m.tp, 9);
  EXPECT_EQ(m.fn, 1);
  EXPECT_EQ(m.fp, 10);
  EXPECT_EQ(m.idSwitches, 1);
  EXPECT_EQ(m.reports, 19);  // the don't-care person's reports are set aside
  EXPECT_NEAR(m.mota, 1.0 - (1 + 10 + 1) / 10.0, 1e-12);
  // IDF1: the best identity match keeps 5 of person 1's 9 matched frames
  // (id 1 covers frames 0-4 but frame 3: 4; id 2 covers 5-9: 5).
  EXPECT_EQ(m.idtp, 5);
  EXPECT_NEAR(m.idf1, 2.0 * 5 / (10 + 19), 1e-12);
  // Identities restart with each sequence: the same ids again are no switch.
  e.beginSequence();
  e.addFrame({truth(1, 0, 3)}, {report(1, 0, 3)});
  EXPECT_EQ(e.result().idSwitches, 1);
}
