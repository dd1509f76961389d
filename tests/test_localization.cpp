// The geometric localizer (METHOD.md sections 1-2): depth of interest, plane
// removal, candidates, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/sources/simulator.hpp"
#include "adhuc/tracking/tracker.hpp"
#include "constructed_scene.hpp"
#include "localization/plane_model.hpp"
#include "near_person.hpp"

using namespace adhuc;
using namespace adhuc::localization;
using namespace constructed;

namespace {

// floorScene's camera (1.2 m up, pitched 10 degrees down) and person-sized
// cylinder (0.25 m radius, 1.7 m tall, centre 3 m ahead), with boxes.
RgbdFrame furnishedScene(const std::vector<LevelBox>& boxes) {
  RgbdFrame f = floorScene(1.2f, 10.0f, true);
  for (int y = 0; y < f.camera.height; ++y)
    for (int x = 0; x < f.camera.width; ++x) {
      const auto [rx, ly, lz] = levelRay(f, x, y, 10.0f);
      float& t = f.depthM.at(x, y);
      for (const auto& b : boxes) {
        const float tb = enterBox(rx, ly, lz, b);
        if (tb < (t > 0 ? t : 1e9f)) t = tb;
      }
    }
  return f;
}

// floorScene's camera and floor with a person bending forward, made of two
// cylinders: legs (0.15 m radius, up to 0.9 m, centre 3.1 m ahead) and a
// torso brought forward over them (0.2 m radius, 0.9 to 1.45 m, centre
// 2.75 m ahead). The torso's front lies 0.4 m before the legs': a depth jump.
RgbdFrame bendingScene() {
  const float h = 1.2f;
  RgbdFrame f = floorScene(h, 10.0f, false);
  for (int y = 0; y < f.camera.height; ++y)
    for (int x = 0; x < f.camera.width; ++x) {
      const auto [rx, ly, lz] = levelRay(f, x, y, 10.0f);
      const float t = std::min(enterCylinder(rx, ly, lz, 0, 3.1f, 0.15f, h - 0.9f, h),
                               enterCylinder(rx, ly, lz, 0, 2.75f, 0.2f, h - 1.45f, h - 0.9f));
      float& d = f.depthM.at(x, y);
      if (t < (d > 0 ? d : 1e9f)) d = t;
    }
  return f;
}

// floorScene's camera and floor with two upright cylinders side by side
// (0.15 m radius, 1.7 m tall, centres 3 m ahead at x = -halfGap and
// +halfGap): two pieces around where floorScene's one person stands, apart
// in the image, as wide together as 2 halfGap + 0.3 m.
RgbdFrame sideBySideScene(float halfGap) {
  const float h = 1.2f;
  RgbdFrame f = floorScene(h, 10.0f, false);
  for (int y = 0; y < f.camera.height; ++y)
    for (int x = 0; x < f.camera.width; ++x) {
      const auto [rx, ly, lz] = levelRay(f, x, y, 10.0f);
      const float t = std::min(enterCylinder(rx, ly, lz, -halfGap, 3.0f, 0.15f, h - 1.7f, h),
                               enterCylinder(rx, ly, lz, halfGap, 3.0f, 0.15f, h - 1.7f, h));
      float& d = f.depthM.at(x, y);
      if (t < (d > 0 ? d : 1e9f)) d = t;
    }
  return f;
}

// Every candidate of a frame big enough to be judged (at least minPoints),
// accepted or rejected: the pieces segmentation made.
std::vector<const Candidate*> piecesOf(const LocalizationResult& r) {
  const auto minPoints = std::size_t(Localizer::Parameters{}.minPoints);
  std::vector<const Candidate*> out;
  for (const auto* list : {&r.people, &r.rejected})
    for (const auto& c : *list)
      if (c.points.size() >= minPoints) out.push_back(&c);
  return out;
}

// The constructed scenes are depth only and their people are cylinders: the
// tests of the geometric stages run without the depth rejector (an
// appearance stage, which refuses a cylinder; judged on real frames in
// test_hog_rejector.cpp).
Localizer::Parameters geometric() {
  Localizer::Parameters p;
  p.useDepthHog = false;
  return p;
}

// The distance of two points on a level floor (floorScene's y is vertical).
float groundGap(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[2] - b[2]); }

}  // namespace

TEST(DepthOfInterest, EachDensityMaximumIsAMetreWideInterval) {
  std::mt19937 rng(1);
  std::normal_distribution<float> a(2.0f, 0.05f), b(4.0f, 0.08f);
  std::vector<float> z;
  for (int i = 0; i < 800; ++i) z.push_back(a(rng)), z.push_back(b(rng));
  const auto found = DepthOfInterest().find(z);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NEAR(found[0].centreM, 2.0f, 0.05f);
  EXPECT_NEAR(found[1].centreM, 4.0f, 0.05f);
  EXPECT_FLOAT_EQ(found[0].farM - found[0].nearM, 1.0f);
  EXPECT_TRUE(DepthOfInterest().find({}).empty());
  EXPECT_TRUE(DepthOfInterest().find({3.0f, 3.1f, 5.0f}).empty());  // too few points for a maximum
}

// The localizer's plane model (host/localization/plane_model.hpp) counts
// and selects exactly the inliers PCL's own perpendicular-plane model does,
// for planes of every tilt (those past the angle count none in both) and
// points whose distances straddle the threshold by an ulp or two, where a
// sum taken in another order would differ.
TEST(PlaneModel, CountsAndSelectsThePointsPclDoes) {
  using Pcl = pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>;
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const double threshold = double(0.05f);
  std::size_t compared = 0, counted = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // A plane, then points on it, beside it and at about the threshold from it.
    Eigen::Vector3f n(0.3f * unit(rng), 1.0f, 0.3f * unit(rng));
    if (trial % 4 == 3) n = Eigen::Vector3f(unit(rng), unit(rng), unit(rng));  // any tilt
    n.normalize();
    const float d = 2.0f * unit(rng);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (int i = 0; i < 3001; ++i) {  // not a multiple of a vector's width
      Eigen::Vector3f p(3 * unit(rng), 3 * unit(rng), 1.5f + 3 * std::abs(unit(rng)));
      p -= (n.dot(p) + d) * n;  // onto the plane, about
      const int kind = i % 3;
      const float off = kind == 0   ? 0.5f * unit(rng)
                        : kind == 1 ? float(threshold) * (1 + 1e-6f * unit(rng))
                                    : -float(threshold) * (1 + 1e-6f * unit(rng));
      p += off * n;
      cloud->push_back({p.x(), p.y(), p.z()});
    }
    Pcl pclModel(cloud, false);
    detail::PlaneModel ours(cloud);
    for (auto* m : {static_cast<Pcl*>(&pclModel), static_cast<Pcl*>(&ours)}) {
      m->setAxis(Eigen::Vector3f(0, 1, 0));
      m->setEpsAngle(20.0 * M_PI / 180.0);
    }
    for (int k = 0; k < 25; ++k) {
      Eigen::VectorXf c(4);
      if (k == 0) {
        c << n.x(), n.y(), n.z(), d;
      } else {
        Eigen::Vector3f m = n + 0.02f * Eigen::Vector3f(unit(rng), unit(rng), unit(rng));
        m.normalize();
        c << m.x(), m.y(), m.z(), d + 0.01f * unit(rng);
      }
      SCOPED_TRACE(::testing::Message() << "trial " << trial << " model " << k);
      const std::size_t want = pclModel.countWithinDistance(c, threshold);
      ASSERT_EQ(ours.countWithinDistance(c, threshold), want);
      pcl::Indices wantInliers, gotInliers{7};  // selecting replaces what was there
      pclModel.selectWithinDistance(c, threshold, wantInliers);
      ours.selectWithinDistance(c, threshold, gotInliers);
      ASSERT_EQ(gotInliers, wantInliers);
      ++compared;
      counted += want;
    }
  }
  EXPECT_EQ(compared, 1000u);
  EXPECT_GT(counted, 100000u);  // the planes within the angle had inliers
}

TEST(PlaneRemoval, FindsTheFloorUnderAPitchedCameraAndRemovesIt) {
  for (float pitch : {0.0f, 12.0f, 25.0f}) {
    SCOPED_TRACE(pitch);
    const RgbdFrame f = floorScene(1.2f, pitch, true);
    const OrganizedCloud cloud = OrganizedCloud::fromFrame(f, 2);
    PlaneRemoval planes;
    const auto r = planes.apply(cloud);
    ASSERT_TRUE(r.ground.has_value());
    EXPECT_NEAR(r.ground->d, 1.2f, 0.03f);  // the camera's height above it
    // Floor points go, the slab's points stay.
    std::size_t floorLeft = 0, slabRemoved = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      const auto& q = cloud.points[i];
      if (q[2] <= 0) continue;
      const float h = r.ground->distance(q);
      if (h < 0.02f && !r.removed[i]) ++floorLeft;
      if (h > 0.2f && r.removed[i]) ++slabRemoved;
    }
    EXPECT_EQ(floorLeft, 0u);
    EXPECT_EQ(slabRemoved, 0u);
    EXPECT_FALSE(r.ceiling.has_value());
    // The next frame, the camera pitched 3 degrees more: the plane follows.
    const auto r2 = planes.apply(OrganizedCloud::fromFrame(floorScene(1.2f, pitch + 3, true), 2));
    ASSERT_TRUE(r2.ground.has_value());
    EXPECT_NEAR(r2.ground->d, 1.2f, 0.03f);
  }
}

TEST(Localizer, APersonSizedObjectOnTheFloorIsACandidateWithItsActualHeight) {
  Localizer loc(geometric());
  const auto r = loc.localize(floorScene(1.2f, 10.0f, true));
  ASSERT_TRUE(r.ground.has_value());
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_NEAR(r.people[0].topHeightM, 1.7f, 0.05f);
  EXPECT_NEAR(r.people[0].widthM, 0.5f, 0.05f);
  EXPECT_NEAR(r.people[0].centroid[2], 2.85f, 0.1f);  // the near surface of the cylinder
}

// A box whose far edge touches the person behind it (a player bending behind
// the occluding box, docs/localization.md "Occluders a person touches"): its
// top runs in depth without a jump up to the body, so box and person are one
// blob. A localizer that found the person alone in the last frame cuts off
// what lies more than bodyDepthM in depth from that person's centroid (the
// box's front), which is then judged on its own; one that has seen nothing
// before (or was reset) keeps the blob whole.
TEST(Localizer, AnOccluderThePersonTouchesIsCutOffAtTheBodysDepth) {
  const float h = 1.2f;  // the floor's level y
  const LevelBox box{-0.35f, 0.35f, h - 0.55f, h, 2.05f, 2.75f};
  const RgbdFrame alone = floorScene(h, 10.0f, true), touching = furnishedScene({box});
  auto personIn = [](const LocalizationResult& r) -> const Candidate* {
    for (const auto& c : r.people)
      if (std::abs(c.topHeightM - 1.7f) < 0.05f) return &c;
    return nullptr;
  };
  // One depth of interest around box and person (a wide Parzen window), so
  // that only the cut can part them: at the paper's 1.0 m a box this deep
  // has its own maximum.
  Localizer::Parameters p = geometric();
  p.depthOfInterest.bandwidthM = 0.5f;
  p.depthOfInterest.widthM = 2.0f;
  Localizer loc(p);
  const auto first = loc.localize(alone);
  ASSERT_EQ(first.people.size(), 1u);
  // Nothing beyond the body: the same person the next frame.
  const auto again = loc.localize(alone);
  ASSERT_EQ(again.people.size(), 1u);
  EXPECT_EQ(again.people[0].points, first.people[0].points);
  const float centroidZ = again.people[0].centroid[2];  // what the next frame's cut uses

  const auto cut = loc.localize(touching);
  const Candidate* person = personIn(cut);
  ASSERT_NE(person, nullptr);
  const float bodyDepth = loc.parameters().bodyDepthM;
  auto withinBody = [&](int i) {
    return std::abs(cut.cloud.points[std::size_t(i)][2] - centroidZ) <= bodyDepth;
  };
  for (int i : person->points) ASSERT_TRUE(withinBody(i));
  // The box's front is a candidate of its own, as tall as the box.
  bool front = false;
  for (const auto* list : {&cut.people, &cut.rejected})
    for (const auto& c : *list)
      if (&c != person && c.min[2] < 2.2f && c.points.size() >= 120u) {
        front = true;
        EXPECT_NEAR(c.topHeightM, 0.55f, 0.05f);
        for (int i : c.points) ASSERT_FALSE(withinBody(i));
      }
  EXPECT_TRUE(front);

  // Without the last frame's person (a fresh or reset localizer, or the cut
  // switched off): one blob, box and person together.
  loc.reset();
  const auto whole = loc.localize(touching);
  const Candidate* joined = personIn(whole);
  ASSERT_NE(joined, nullptr);
  EXPECT_LT(joined->min[2], 2.2f);
  Localizer::Parameters off = p;
  off.bodyDepthM = 0;
  Localizer noCut(off);
  noCut.localize(alone);
  const auto kept = noCut.localize(touching);
  joined = personIn(kept);
  ASSERT_NE(joined, nullptr);
  EXPECT_LT(joined->min[2], 2.2f);
}

// A sudden join (docs/localization.md): a person of whom only the upper
// body shows (a torso-sized cylinder 0.7 m tall, its top 1.7 m above the
// floor, 3 m ahead) is joined the next frame by a box whose top meets the
// torso and whose front lies 0.4 m before it, within the body's depth, so
// the body-depth cut cannot part them. The candidate grows several times
// over in one frame: only what lies within the torso's last extent (and
// the motion margin) stays with the person, the rest is judged alone.
TEST(Localizer, AnOccluderJoinedInOneFrameIsCutToTheLastExtent) {
  const float h = 1.2f, pitch = 10.0f;
  auto scene = [&](bool withBox) {
    RgbdFrame f = floorScene(h, pitch, false);
    const LevelBox box{-0.5f, 0.5f, h - 1.0f, h, 2.6f, 3.0f};
    for (int y = 0; y < f.camera.height; ++y)
      for (int x = 0; x < f.camera.width; ++x) {
        const auto [rx, ly, lz] = levelRay(f, x, y, pitch);
        float t = enterCylinder(rx, ly, lz, 0, 3.0f, 0.25f, h - 1.7f, h - 1.0f);
        if (withBox) t = std::min(t, enterBox(rx, ly, lz, box));
        float& d = f.depthM.at(x, y);
        if (t < (d > 0 ? d : 1e9f)) d = t;
      }
    return f;
  };
  const RgbdFrame torso = scene(false), joined = scene(true);
  Localizer::Parameters p = geometric();
  p.depthOfInterest.bandwidthM = 0.5f;  // one interval around both, as above
  p.depthOfInterest.widthM = 2.0f;
  p.useHog = false;
  auto tallest = [](const LocalizationResult& r) -> const Candidate* {
    const Candidate* best = nullptr;
    for (const auto& c : r.people)
      if (!best || c.topHeightM > best->topHeightM) best = &c;
    return best;
  };
  Localizer loc(p);
  const auto first = loc.localize(torso);
  ASSERT_EQ(first.people.size(), 1u);
  const Candidate last = first.people[0];
  EXPECT_NEAR(last.topHeightM, 1.7f, 0.05f);
  const auto cut = loc.localize(joined);
  const Candidate* person = tallest(cut);
  ASSERT_NE(person, nullptr);
  const float m = loc.parameters().bodyMotionM;
  for (int i : person->points)
    for (std::size_t k = 0; k < 3; ++k) {
      const float x = cut.cloud.points[std::size_t(i)][k];
      ASSERT_GE(x, last.min[k] - m - 1e-4f);
      ASSERT_LE(x, last.max[k] + m + 1e-4f);
    }
  EXPECT_LT(double(person->points.size()), 2.0 * double(last.points.size()));
  // The rest of the box is a candidate of its own (accepted or rejected).
  bool rest = false;
  for (const auto* list : {&cut.people, &cut.rejected})
    for (const auto& c : *list)
      rest = rest || (&c != person && c.points.size() > last.points.size());
  EXPECT_TRUE(rest);
  // Off, or without the last frame's person: box and torso stay one.
  Localizer::Parameters off = p;
  off.suddenGrowthFactor = 0;
  for (Localizer other : {Localizer(off), Localizer(p)}) {
    if (other.parameters().suddenGrowthFactor > 0)
      other.reset();
    else
      other.localize(torso);
    const auto whole = other.localize(joined);
    const Candidate* both = tallest(whole);
    ASSERT_NE(both, nullptr);
    EXPECT_GT(double(both->points.size()), 3.0 * double(last.points.size()));
  }
}

TEST(Localizer, PartsOfABodyTheLastFrameSawWholeAreOneCandidate) {
  const RgbdFrame standing = floorScene(1.2f, 10.0f, true), bending = bendingScene();
  // Seen alone, the bent body is two pieces, torso and legs, whose centroids
  // are too far apart for the generic merge.
  Localizer fresh(geometric());
  const auto alone = fresh.localize(bending);
  const auto apart = piecesOf(alone);
  ASSERT_EQ(apart.size(), 2u);
  EXPECT_GT(groundGap(apart[0]->centroid, apart[1]->centroid), fresh.parameters().mergeDistanceM);

  // After a frame that saw the person whole, both pieces lie within 0.3 m of
  // where the body was: one candidate, torso and legs, as tall as the torso.
  Localizer loc(geometric());
  ASSERT_EQ(loc.localize(standing).people.size(), 1u);
  const auto withMemory = loc.localize(bending);
  const auto joined = piecesOf(withMemory);
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_EQ(joined[0]->points.size(), apart[0]->points.size() + apart[1]->points.size());
  EXPECT_NEAR(joined[0]->topHeightM, 1.45f, 0.05f);
  EXPECT_LT(joined[0]->min[2], 2.7f);  // the torso's front
  EXPECT_GT(joined[0]->max[2], 3.0f);  // the legs

  // Forgotten (reset) or switched off: two pieces again.
  loc.reset();
  const auto forgotten = loc.localize(bending);
  EXPECT_EQ(piecesOf(forgotten).size(), 2u);
  Localizer::Parameters off = geometric();
  off.lastPersonMergeM = 0;
  Localizer noMerge(off);
  noMerge.localize(standing);
  const auto unmerged = noMerge.localize(bending);
  EXPECT_EQ(piecesOf(unmerged).size(), 2u);
}

// The merge's width limit: pieces around where one person stood last frame
// join only while the body stays no wider than one person
// (maxPersonWidthM). Two pieces 0.34 m apart (wider apart than the generic
// merge joins) make a 0.64 m body and join; 0.5 m apart they would make a
// 0.8 m one (two people who stepped apart, or a pair split at their heads)
// and stay two, though each lies within lastPersonMergeM of the last
// person.
TEST(Localizer, PiecesAroundALastPersonJoinOnlyAsWideAsOnePerson) {
  const RgbdFrame standing = floorScene(1.2f, 10.0f, true);
  for (const float halfGap : {0.17f, 0.25f}) {
    SCOPED_TRACE(halfGap);
    const RgbdFrame scene = sideBySideScene(halfGap);
    Localizer fresh(geometric());
    const auto alone = fresh.localize(scene);
    const auto apart = piecesOf(alone);
    ASSERT_EQ(apart.size(), 2u);
    EXPECT_GT(groundGap(apart[0]->centroid, apart[1]->centroid), fresh.parameters().mergeDistanceM);

    Localizer loc(geometric());
    const auto first = loc.localize(standing);
    ASSERT_EQ(first.people.size(), 1u);
    const auto& last = first.people[0].centroid;
    for (const Candidate* c : apart)
      EXPECT_LT(groundGap(c->centroid, last), loc.parameters().lastPersonMergeM);
    const auto next = loc.localize(scene);
    const auto after = piecesOf(next);
    const float together = 2 * halfGap + 0.3f;
    if (together <= loc.parameters().maxPersonWidthM) {
      ASSERT_EQ(after.size(), 1u);
      EXPECT_EQ(after[0]->points.size(), apart[0]->points.size() + apart[1]->points.size());
      EXPECT_NEAR(after[0]->widthM, together, 0.05f);
    } else {
      ASSERT_EQ(after.size(), 2u);
      for (const Candidate* c : after) EXPECT_NEAR(c->widthM, 0.3f, 0.05f);
    }
  }
}

// The one rule for frames without color (SelectedLocalizer): recognition
// sends a depth-only frame to the engine's localizer when the baseline (whose
// HOG needs color) is chosen; the localization commands measure the baseline
// as it is; a frame with color goes to the baseline either way.
TEST(SelectedLocalizer, DepthOnlyFramesGoToTheEngineOnlyWhenAsked) {
  const RgbdFrame depthOnly = floorScene(1.2f, 10.0f, true);
  SelectedLocalizer recognition(LocalizerKind::Baseline, geometric(), /*engineOnDepthOnly=*/true);
  SelectedLocalizer measured(LocalizerKind::Baseline, geometric(), /*engineOnDepthOnly=*/false);
  SelectedLocalizer engine(LocalizerKind::AdHuC, geometric(), /*engineOnDepthOnly=*/false);
  EXPECT_EQ(recognition.kind(), LocalizerKind::Baseline);
  EXPECT_EQ(engine.kind(), LocalizerKind::AdHuC);
  ASSERT_NE(measured.baseline(), nullptr);
  EXPECT_EQ(measured.engine(), nullptr);
  ASSERT_NE(recognition.engine(), nullptr);
  EXPECT_EQ(engine.baseline(), nullptr);

  EXPECT_EQ(engine.localize(depthOnly).people.size(), 1u);
  EXPECT_EQ(recognition.localize(depthOnly).people.size(), 1u);
  const auto asIs = measured.localize(depthOnly);
  EXPECT_TRUE(asIs.people.empty());
  EXPECT_EQ(asIs.hogSkipped, "depth only");
  EXPECT_EQ(recognition.baseline()->windowsPerFrame(), 0);  // not asked yet

  RgbdFrame colored = depthOnly;
  colored.color = Image<Rgb8>(colored.camera.width, colored.camera.height, Rgb8{128, 128, 128});
  const auto byBaseline = BaselineLocalizer().localize(colored);
  const auto r = recognition.localize(colored);
  EXPECT_GT(recognition.baseline()->windowsPerFrame(), 0);
  EXPECT_EQ(r.people.size(), byBaseline.people.size());
  EXPECT_EQ(r.hogSkipped, byBaseline.hogSkipped);
}

// Every person at least half visible in simulated frames (easy preset) has a
// candidate within 0.5 m of its centre. (Precision needs the HOG rejector.)
TEST(Localizer, FindsEveryMostlyVisibleSimulatedPerson) {
  auto cfg = sim::SimConfig::preset("easy");
  cfg.rounds = 1;
  cfg.roundSeconds = 4.0;
  sim::SceneSimulator s(cfg, 4);
  Localizer loc;
  int frames = 0, people = 0, found = 0;
  while (auto f = s.next()) {
    if (frames++ % 15) continue;
    const auto r = loc.localize(*f);
    for (const auto& t : *f->truth) {
      if (t.visible.value_or(0) < 0.5) continue;
      ++people;
      for (const auto& c : r.people) {
        if (nearPerson(c, t)) {
          ++found;
          break;
        }
      }
    }
  }
  EXPECT_GT(people, 10);
  EXPECT_EQ(found, people);
}

TEST(Localizer, BadFramesGiveNoPeopleAndNoCrash) {
  Localizer loc;
  RgbdFrame empty;
  empty.depthM = Image<float>(640, 480, 0.0f);
  auto r = loc.localize(empty);
  EXPECT_TRUE(r.people.empty());
  EXPECT_FALSE(r.ground.has_value());
  EXPECT_TRUE(r.heightSkipped);

  RgbdFrame nan;
  nan.depthM = Image<float>(640, 480, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(loc.localize(nan).people.empty());

  // No floor in view: the height rejector cannot run and says so.
  RgbdFrame wall;
  wall.depthM = Image<float>(640, 480, 2.0f);
  r = loc.localize(wall);
  EXPECT_TRUE(r.heightSkipped);
  EXPECT_TRUE(r.people.empty());  // a flat wall: the surface-normal rejector
  EXPECT_GT(r.rejections[std::size_t(Rejector::SurfaceNormal)] +
                r.rejections[std::size_t(Rejector::Size)],
            0);

  EXPECT_THROW(OrganizedCloud::fromFrame(wall, 0), InvalidArgument);
}

// No floor in view (docs/localization.md "Frames with no floor"): a
// candidate's own vertical extent still has to reach a person's least
// height (0.4 m). Before a wall 4 m away, a ball 0.24 m across is refused by
// the height stage, an upright cylinder 0.3 m wide and 0.8 m tall (a bust)
// is kept.
TEST(Localizer, WithNoFloorACandidateStillNeedsAPersonsLeastHeight) {
  RgbdFrame f;
  f.depthM = Image<float>(640, 480, 4.0f);
  const CameraIntrinsics& k = f.camera;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const float rx = float((x - k.cx) / k.fx), ry = float((y - k.cy) / k.fy);
      // The ball: centre (-0.6, 0, 2), radius 0.12; the ray (rx, ry, 1) t.
      const float bx = -0.6f, bz = 2.0f, r = 0.12f;
      const float a = rx * rx + ry * ry + 1, b = -2 * (rx * bx + bz),
                  cc = bx * bx + bz * bz - r * r;
      const float disc = b * b - 4 * a * cc;
      if (disc >= 0) f.depthM.at(x, y) = (-b - std::sqrt(disc)) / (2 * a);
      // The cylinder: axis x = 0.5, z = 2.2, radius 0.15, y from -0.4 to 0.4.
      const float cx = 0.5f, cz = 2.2f, cr = 0.15f;
      const float a2 = rx * rx + 1, b2 = -2 * (rx * cx + cz), c2 = cx * cx + cz * cz - cr * cr;
      const float d2 = b2 * b2 - 4 * a2 * c2;
      if (d2 >= 0) {
        const float t = (-b2 - std::sqrt(d2)) / (2 * a2);
        if (std::abs(ry * t) <= 0.4f) f.depthM.at(x, y) = t;
      }
    }
  Localizer::Parameters p;
  p.useDepthHog = false;  // the geometric stages alone
  Localizer loc(p);
  const auto r = loc.localize(f);
  EXPECT_FALSE(r.ground.has_value());
  EXPECT_TRUE(r.heightSkipped);
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_NEAR(r.people[0].centroid[0], 0.5f, 0.1f);
  EXPECT_NEAR(r.people[0].topHeightM, 0.8f, 0.05f);
  bool ballRefused = false;
  for (std::size_t i = 0; i < r.rejected.size(); ++i)
    ballRefused = ballRefused || (r.rejectedBy[i] == Rejector::Height &&
                                  std::abs(r.rejected[i].centroid[0] + 0.6f) < 0.1f);
  EXPECT_TRUE(ballRefused);
}

// Someone right in front of the sensor fills the whole frame: no floor is in
// view, so the height rejector and the metric HOG window cannot run (both
// say so); the blob is kept or rejected by the size and shape stages, and
// nothing crashes. docs/localization.md, "Bad input".
TEST(Localizer, APersonFillingTheFrameIsHandled) {
  RgbdFrame f;
  f.depthM = Image<float>(640, 480, 0.0f);
  f.color = Image<Rgb8>(640, 480, Rgb8{120, 90, 60});
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const double u = (x - 320) / 320.0;
      f.depthM.at(x, y) = float(0.6 + 0.15 * u * u);  // a torso's curve, 0.6-0.75 m away
    }
  Localizer loc;
  const auto r = loc.localize(f);
  EXPECT_FALSE(r.ground.has_value());
  EXPECT_TRUE(r.heightSkipped);
  EXPECT_EQ(r.hogSkipped, "no ground");
  EXPECT_LE(r.people.size(), 1u);
  tracking::Tracker t;
  const int confirm = t.parameters().confirmFrames;
  for (int i = 0; i < confirm + 2; ++i) {
    f.index = i;
    const auto regions = t.update(f, loc.localize(f));
    if (i >= confirm - 1) {
      EXPECT_EQ(regions.size(), r.people.size());
    }
  }
}
