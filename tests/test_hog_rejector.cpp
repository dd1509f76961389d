// The HOG rejector (METHOD.md sec. 2, rejector 4), its models and training,
// and the whole localizer's golden results on real data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "adhuc/files.hpp"
#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/localization/rejector_training.hpp"
#include "adhuc/sources/pcd_sequence.hpp"
#include "adhuc/sources/simulator.hpp"
#include "constructed_scene.hpp"
#include "error_of.hpp"
#include "near_person.hpp"
#include "one_frame_source.hpp"
#include "shared_data.hpp"
#include "temp_dir.hpp"

using namespace adhuc;
using namespace adhuc::localization;

TEST(HogModel, TheShippedModelLoadsAndFitsItsWindow) {
  const auto m = HogModel::simDefault();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->window.width, 64);
  EXPECT_EQ(m->window.height, 96);
  EXPECT_EQ(m->weights.size(), m->featureCount());
  EXPECT_EQ(m->featureCount(), 2772u);  // 7 x 11 blocks of 2 x 2 cells x 9 bins
  EXPECT_GT(m->window.metresTall, 0.0f);
  const HogModel cv = HogModel::openCvPedestrian();
  EXPECT_EQ(cv.weights.size(), 3780u);
  EXPECT_EQ(cv.weights.size(), cv.featureCount());
}

TEST(HogModel, SaveLoadRoundTripsAndDefectsNameTheField) {
  TempDir tmp;
  HogModel m = *HogModel::simDefault();
  m.threshold = -0.25f;
  m.save(tmp.path / "m.json");
  const HogModel back = HogModel::load(tmp.path / "m.json");
  EXPECT_EQ(back.weights, m.weights);
  EXPECT_EQ(back.bias, m.bias);
  EXPECT_EQ(back.threshold, -0.25f);
  EXPECT_EQ(back.window.height, 96);

  auto write = [&](const std::string& text) {
    writeFileAtomically(tmp.path / "bad.json", text);
    return errorOf([&] { HogModel::load(tmp.path / "bad.json"); });
  };
  std::string text = m.toJson();
  EXPECT_NE(write("{}").find("format: missing"), std::string::npos);
  EXPECT_NE(write(R"({"format": "adhuc-hog-rejector/9"})").find("format: expected"),
            std::string::npos);
  nlohmann::json j = nlohmann::json::parse(text);
  j["weights"] = {1, 2};
  EXPECT_NE(write(j.dump()).find("weights: expected 2772 numbers"), std::string::npos);
  j = nlohmann::json::parse(text);
  j["window"]["width"] = 60;
  EXPECT_NE(write(j.dump()).find("window: a dalal-triggs window needs sides"), std::string::npos);
  EXPECT_NE(write(text.substr(0, text.size() / 2)).find("not valid JSON"), std::string::npos);
  EXPECT_NE(errorOf([&] { HogModel::load(tmp.path / "absent.json"); }).find("absent.json"),
            std::string::npos);
  EXPECT_THROW(HogModel::fromSpec("pcl"), InvalidArgument);
}

// What a recognition model records of the window model its people were
// found with: the same for the same weights under any name and from its file,
// different for one changed weight, flag or threshold.
TEST(HogModel, TheFingerprintFollowsTheWeightsNotTheName) {
  TempDir tmp;
  HogModel m = *HogModel::simDefault();
  const std::string fp = m.fingerprint();
  EXPECT_EQ(fp.size(), 16u);
  EXPECT_EQ(fp.find_first_not_of("0123456789abcdef"), std::string::npos) << fp;
  m.save(tmp.path / "m.json");
  EXPECT_EQ(HogModel::load(tmp.path / "m.json").fingerprint(), fp);
  HogModel renamed = m;
  renamed.name = "another name";
  EXPECT_EQ(renamed.fingerprint(), fp);
  HogModel changed = m;
  changed.weights[1234] = std::nextafter(changed.weights[1234], 1.0f);
  EXPECT_NE(changed.fingerprint(), fp);
  changed = m;
  changed.threshold += 0.5f;
  EXPECT_NE(changed.fingerprint(), fp);
  changed = m;
  changed.gammaCorrection = true;
  EXPECT_NE(changed.fingerprint(), fp);
  changed = m;
  changed.window.maskBackground = !m.window.maskBackground;
  EXPECT_NE(changed.fingerprint(), fp);
  EXPECT_NE(HogModel::openCvPedestrian().fingerprint(), fp);
  // The shipped window model's, as models/README.md gives it: a retrained
  // file must say its own there.
  EXPECT_EQ(simWindowModel()->fingerprint(), "f9c9cce94b839aa5");
}

// The depth-only frames' model: its window shows depth and hangs from the
// candidate's top; files keep both, the fingerprint tells it from the same
// weights over color, and a bad value names its field.
TEST(HogModel, TheDepthModelSaysWhatItsWindowShows) {
  TempDir tmp;
  const HogModel m = HogModel::fromSpec("sim-depth");
  EXPECT_EQ(m.window.input, WindowInput::Depth);
  EXPECT_EQ(m.window.anchor, WindowAnchor::Top);
  EXPECT_EQ(m.weights.size(), m.featureCount());
  EXPECT_EQ(m.fingerprint(), HogModel::simDepthDefault()->fingerprint());
  m.save(tmp.path / "d.json");
  const HogModel back = HogModel::load(tmp.path / "d.json");
  EXPECT_EQ(back.window.input, WindowInput::Depth);
  EXPECT_EQ(back.window.anchor, WindowAnchor::Top);
  EXPECT_EQ(back.fingerprint(), m.fingerprint());
  HogModel color = m;
  color.window.input = WindowInput::Color;
  EXPECT_NE(color.fingerprint(), m.fingerprint());
  HogModel ground = m;
  ground.window.anchor = WindowAnchor::Ground;
  EXPECT_NE(ground.fingerprint(), m.fingerprint());
  nlohmann::json j = nlohmann::json::parse(m.toJson());
  j["window"]["anchor"] = "side";
  writeFileAtomically(tmp.path / "bad.json", j.dump());
  EXPECT_NE(errorOf([&] { HogModel::load(tmp.path / "bad.json"); }).find("window.anchor: expected"),
            std::string::npos);
  j = nlohmann::json::parse(m.toJson());
  j["window"]["input"] = "infrared";
  writeFileAtomically(tmp.path / "bad.json", j.dump());
  EXPECT_NE(errorOf([&] { HogModel::load(tmp.path / "bad.json"); }).find("window.input: expected"),
            std::string::npos);
  // A color model cannot be the depth-only frames' rejector.
  Localizer::Parameters p;
  p.depthHog = HogModel::simDefault();
  EXPECT_THROW(Localizer{p}, InvalidArgument);
}

TEST(HogModel, ReadsPclsTrainedSvm) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/trainedLinearSVMForPeopleDetectionWithHOG.yaml");
  const HogModel m =
      HogModel::pcl(sharedData("pcl/trainedLinearSVMForPeopleDetectionWithHOG.yaml"));
  EXPECT_EQ(m.weights.size(), 3024u);
  EXPECT_FLOAT_EQ(m.bias, -4.1021f);  // PCL subtracts b
  EXPECT_EQ(m.descriptor, HogDescriptor::Pcl);
  TempDir tmp;
  writeFileAtomically(tmp.path / "p.yaml",
                      "window_height: 128\nwindow_width: 64\nb: 1\nweights: [1, x]\n");
  EXPECT_NE(errorOf([&] { HogModel::pcl(tmp.path / "p.yaml"); }).find("weights[1]"),
            std::string::npos);
}

TEST(LinearSvm, SeparatesSeparableDataAndIsDeterministic) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 0.3f);
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  for (int i = 0; i < 400; ++i) {
    const int c = i % 3 == 0 ? 1 : -1;  // unbalanced classes
    x.push_back({n(rng) + c * 1.0f, n(rng), n(rng) - c * 0.5f});
    y.push_back(c);
  }
  LinearSvmTraining o;
  o.c = 1.0;
  const LinearSvm a = trainLinearSvm(x, y, o), b = trainLinearSvm(x, y, o);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.bias, b.bias);
  int right = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double s = a.bias;
    for (std::size_t k = 0; k < 3; ++k) s += a.weights[k] * x[i][k];
    right += (s > 0) == (y[i] > 0);
  }
  EXPECT_GE(right, 396);
  EXPECT_THROW(trainLinearSvm({{1.0f}}, {1}), InvalidArgument);  // one class only
}

namespace {

// A white box 0.4 m wide and 0.6 m tall standing on the floor 3 m ahead of a
// level camera 1 m above the floor (y is down), and the box as the one
// candidate of its frame, with the floor's plane.
struct BoxScene {
  static constexpr float camHeight = 1.0f, z = 3.0f, objTop = 0.6f;
  RgbdFrame f;
  OrganizedCloud cloud;
  Candidate c;
  Plane ground;
  BoxScene() {
    f.color = Image<Rgb8>(640, 480, Rgb8{0, 0, 0});
    f.depthM = Image<float>(640, 480, 0.0f);
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x) {
        const double X = (x - f.camera.cx) * z / f.camera.fx;
        const double Y = (y - f.camera.cy) * z / f.camera.fy;
        if (std::abs(X) < 0.2 && Y < camHeight && Y > camHeight - objTop) {
          f.depthM.at(x, y) = z;
          f.color.at(x, y) = Rgb8{255, 255, 255};
        }
      }
    cloud = OrganizedCloud::fromFrame(f, 2);
    for (std::size_t i = 0; i < cloud.points.size(); ++i)
      if (cloud.points[i][2] > 0) c.points.push_back(int(i));
    c.centroid = {0.0f, camHeight - objTop / 2, z};
    int u0 = 1 << 20, v0 = 1 << 20, u1 = 0, v1 = 0;
    for (int i : c.points)
      u0 = std::min(u0, i % cloud.width), u1 = std::max(u1, i % cloud.width),
      v0 = std::min(v0, i / cloud.width), v1 = std::max(v1, i / cloud.width);
    c.box = {u0 * 2, v0 * 2, (u1 - u0 + 1) * 2, (v1 - v0 + 1) * 2};
    ground.normal = {0, -1, 0};
    ground.d = camHeight;  // n.p + d = 0 at y = camHeight
  }
};

}  // namespace

// The window is metric: its bottom row is the ground, and a 0.6 m object
// fills only the bottom quarter of a 2.4 m window, wherever it stands.
TEST(ProjectCandidate, PlacesTheCandidateByItsRealSize) {
  const BoxScene box;
  const RgbdFrame& f = box.f;
  const OrganizedCloud& cloud = box.cloud;
  const Candidate& c = box.c;
  const Plane& ground = box.ground;
  const PersonWindow w;  // 64x96, 2.4 m
  const Image<Rgb8> win = projectCandidate(f, cloud, c, ground, w);
  ASSERT_EQ(win.width(), 64);
  ASSERT_EQ(win.height(), 96);
  int top = 96, bottom = -1, left = 64, right = -1;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 64; ++x)
      if (win.at(x, y).r > 128)
        top = std::min(top, y), bottom = std::max(bottom, y), left = std::min(left, x),
        right = std::max(right, x);
  EXPECT_NEAR(bottom, 95, 1);                   // on the ground row
  EXPECT_NEAR(bottom - top + 1, 96 * 0.25, 2);  // 0.6 of 2.4 m
  EXPECT_NEAR(right - left + 1, 64 * 0.4 / 1.6, 2);
  EXPECT_NEAR((left + right) / 2.0, 31.5, 1.5);  // centred
  // No color: no window (the cascade then skips HOG and says so).
  RgbdFrame depthOnly = f;
  depthOnly.color = {};
  EXPECT_TRUE(projectCandidate(depthOnly, cloud, c, ground, w).empty());
  EXPECT_TRUE(projectCandidate(f, cloud, c, std::nullopt, w).empty());
}

// The depth window (depthWindow(): 64x96 over 1.2 m) hangs from the
// candidate's top, ground or not, and shows its depth as grey: a box 0.6 m
// tall standing 3 m ahead fills rows 9.6 to 57.6 (a tenth of 1.2 m above
// its top), 0.4 of 0.8 m across, grey 160 at the centroid's depth, black
// around it; and needs no color.
TEST(ProjectCandidate, TheDepthWindowHangsFromTheTopAndShowsDepth) {
  BoxScene box;
  box.f.color = {};  // depth only
  const RgbdFrame& f = box.f;
  const OrganizedCloud& cloud = box.cloud;
  const Candidate& c = box.c;
  const Plane& ground = box.ground;
  const PersonWindow w = depthWindow();
  for (const std::optional<Plane>& g : {std::optional<Plane>(ground), std::optional<Plane>()}) {
    const Image<Rgb8> win = projectCandidate(f, cloud, c, g, w);
    ASSERT_EQ(win.width(), 64);
    ASSERT_EQ(win.height(), 96);
    int top = 96, bottom = -1, left = 64, right = -1;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 64; ++x) {
        const Rgb8 p = win.at(x, y);
        EXPECT_TRUE(p.r == p.g && p.g == p.b);  // grey
        if (p.r > 100)
          top = std::min(top, y), bottom = std::max(bottom, y), left = std::min(left, x),
          right = std::max(right, x);
      }
    EXPECT_NEAR(top, 9.6, 1.5) << g.has_value();
    EXPECT_NEAR(bottom + 1, 57.6, 1.5) << g.has_value();
    EXPECT_NEAR(right - left + 1, 64 * 0.4 / 0.8, 2);
    EXPECT_NEAR((left + right) / 2.0, 31.5, 1.5);
    EXPECT_EQ(win.at(32, 30).r, 160);  // the centroid's depth
    EXPECT_EQ(win.at(32, 80).r, 0);    // below the box: nothing
  }
}

TEST(Localizer, DepthOnlyFramesRunTheDepthRejectorAndSayWhenNot) {
  RgbdFrame f;
  f.depthM = Image<float>(640, 480, 2.0f);
  Localizer loc;
  ASSERT_NE(loc.depthHogModel(), nullptr);
  EXPECT_EQ(loc.localize(f).hogSkipped, "");
  Localizer::Parameters p;
  p.useDepthHog = false;
  EXPECT_EQ(Localizer(p).localize(f).hogSkipped, "depth only");
  p.useHog = false;
  p.useDepthHog = true;
  f.color = Image<Rgb8>(640, 480, Rgb8{9, 9, 9});
  EXPECT_EQ(Localizer(p).localize(f).hogSkipped, "disabled");
}

// Golden: PCL's five_people.pcd holds exactly five people.
TEST(LocalizerGolden, FivePeopleInPclsFivePeopleFrame) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  const RgbdFrame f = pcd::readOrganizedPcd(sharedData("pcl/five_people.pcd")).frame;
  Localizer loc;
  const auto r = loc.localize(f);
  ASSERT_TRUE(r.ground.has_value());
  ASSERT_EQ(r.people.size(), 5u);
  for (const auto& c : r.people) {
    EXPECT_GT(c.topHeightM, 1.5f);  // adults
    EXPECT_LT(c.topHeightM, 2.0f);
    EXPECT_GT(c.box.height, 300);
  }
  // Boxes of different people do not nest.
  for (std::size_t i = 1; i < r.people.size(); ++i)
    EXPECT_GE(r.people[i].box.x + r.people[i].box.width / 2,
              r.people[i - 1].box.x + r.people[i - 1].box.width);
}

// Golden: the same frame read without its color (a depth camera): the depth
// rejector keeps the five people and refuses what the geometric stages let
// through (a shelf edge, an object on the floor).
TEST(LocalizerGolden, FivePeopleInPclsFivePeopleFrameWithoutItsColor) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  RgbdFrame f = pcd::readOrganizedPcd(sharedData("pcl/five_people.pcd")).frame;
  f.color = {};
  Localizer loc;
  const auto r = loc.localize(f);
  EXPECT_EQ(r.hogSkipped, "");
  ASSERT_EQ(r.people.size(), 5u);
  for (const auto& c : r.people) EXPECT_GT(c.topHeightM, 1.5f);
  Localizer::Parameters p;
  p.useDepthHog = false;  // what the depth rejector is for
  EXPECT_GT(Localizer(p).localize(f).people.size(), 5u);
}

// Golden: PCL's grabber frames show a room with no people, with or without
// their color.
TEST(LocalizerGolden, NobodyInPclsGrabberFrames) {
  for (const char* kind : {"tiff", "pclzf"}) {
    const std::string rel = std::string("pcl/grabber_sequences/") + kind;
    if (!std::filesystem::exists(sharedData(rel))) GTEST_SKIP() << sharedData(rel) << " is absent";
    for (const bool withColor : {true, false}) {
      pcd::GrabberSequenceSource src(sharedData(rel));
      Localizer loc;
      int frames = 0;
      while (auto f = src.next()) {
        ++frames;
        if (!withColor) f->color = {};
        EXPECT_TRUE(loc.localize(*f).people.empty())
            << kind << " frame " << f->index << (withColor ? "" : " without color");
      }
      EXPECT_EQ(frames, 3);
    }
  }
}

// PCL's person.pcd, depth only, no floor in view: a person's head and
// shoulders 0.75 m away, cut by the frame's bottom edge, before a wall, a
// door and clutter. The person is found and the clutter refused (by the
// no-floor height rule and the depth rejector); the door, a person-sized
// upright rectangle 2.6 m away, still passes (issue 31's target of exactly
// one is not met: docs/localization.md).
TEST(LocalizerGolden, ThePersonInPclsPersonFrameIsFoundAndTheClutterRefused) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/person.pcd");
  const RgbdFrame f = pcd::readOrganizedPcd(sharedData("pcl/person.pcd")).frame;
  ASSERT_FALSE(f.hasColor());
  Localizer loc;
  const auto r = loc.localize(f);
  EXPECT_FALSE(r.ground.has_value());
  ASSERT_LE(r.people.size(), 2u);
  int person = 0;
  for (const auto& c : r.people) {
    const bool near = std::abs(c.centroid[2] - 0.75f) < 0.1f;
    person += near;
    if (!near) {
      EXPECT_GT(c.topHeightM, 1.4f) << "only the door may pass beside the person";
    }
  }
  EXPECT_EQ(person, 1);
  Localizer::Parameters p;
  p.useDepthHog = false;
  EXPECT_GT(Localizer(p).localize(f).people.size(), r.people.size());
}

// The cascade with the shipped model on simulated clutter: over a stretch
// of a benchmark test scene, most people at least half visible are found and
// almost nothing else is (the full figures: docs/localization.md).
TEST(LocalizerGolden, SimulatedSceneRecallAndPrecision) {
  const auto seeds = sim::benchmarkSeeds();
  sim::SceneSimulator s(sim::SimConfig::preset("paper"), seeds[1]);  // a test scene
  Localizer loc;
  int people = 0, found = 0, reported = 0, right = 0;
  for (int n = 0; n < 120; ++n) {
    auto f = s.next();
    ASSERT_TRUE(f.has_value());
    const auto r = loc.localize(*f);
    if (n % 4) continue;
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
    for (const auto& c : r.people) {
      ++reported;
      for (const auto& t : *f->truth) {
        if (nearPerson(c, t)) {
          ++right;
          break;
        }
      }
    }
  }
  ASSERT_GT(people, 30);
  EXPECT_GE(double(found) / people, 0.9) << found << "/" << people;
  EXPECT_GE(double(right) / reported, 0.9) << right << "/" << reported;
}

TEST(RejectorTraining, CollectsLabelledWindowsAndTrains) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.rounds = 1;
  cfg.roundSeconds = 2.0;
  sim::SceneSimulator s(cfg, 11);
  RejectorTraining o;
  o.every = 6;
  RejectorSamples samples;
  collectRejectorSamples(s, o, samples);
  EXPECT_GT(samples.positives, 10);
  EXPECT_GT(samples.negatives, 10);
  EXPECT_EQ(samples.x.size(), std::size_t(samples.positives + samples.negatives));
  const TrainedRejector t = trainRejector(samples, o, "test");
  EXPECT_EQ(t.model.weights.size(), 2772u);
  EXPECT_GE(t.trainRecall, 0.98);
  EXPECT_LE(t.model.threshold, 0.0f);
  // A source without ground truth cannot train.
  RgbdFrame f;
  f.depthM = Image<float>(640, 480, 2.0f);
  f.color = Image<Rgb8>(640, 480);
  OneFrameSource nt(f, "no-truth");
  const std::string e = errorOf([&] { collectRejectorSamples(nt, o, samples); });
  EXPECT_NE(e.find("no-truth: frame 0: truth"), std::string::npos) << e;
}

// The depth-only frames' rejector trains from depth alone: each positive
// gives one more positive (cut below a row) and two negatives (its filled
// bounding rectangle, whole and cut); a recording of a room without people
// gives negatives only and needs no ground truth.
TEST(RejectorTraining, TrainsADepthModelWithoutColor) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.rounds = 1;
  cfg.roundSeconds = 2.0;
  sim::SceneSimulator s(cfg, 11);
  RejectorTraining o;
  o.every = 6;
  o.window = depthWindow();
  RejectorSamples samples;
  collectRejectorSamples(s, o, samples);
  EXPECT_GT(samples.positives, 20);
  EXPECT_EQ(samples.positives % 2, 0);  // each with its cut copy
  EXPECT_EQ(samples.augmented, samples.positives / 2 * 3);
  EXPECT_GT(samples.negatives, samples.augmented / 3 * 2);
  const TrainedRejector t = trainRejector(samples, o, "depth test");
  EXPECT_EQ(t.model.window.input, WindowInput::Depth);
  EXPECT_EQ(t.model.window.anchor, WindowAnchor::Top);
  EXPECT_GE(t.trainRecall, 0.98);

  RgbdFrame f = constructed::floorScene(1.2f, 10.0f, true);  // a person-sized cylinder, depth only
  OneFrameSource room(f, "room");
  RejectorTraining empty = o;
  empty.nobodyInView = true;
  RejectorSamples fromRoom;
  collectRejectorSamples(room, empty, fromRoom);
  EXPECT_EQ(fromRoom.positives, 0);
  EXPECT_GT(fromRoom.negatives, 0);
  EXPECT_EQ(fromRoom.augmented, 0);
}

// Where the source says what each pixel shows, the room and furniture beside
// a person become negatives; without it they stay left out, and nothing else
// changes. The scene: constructed::floorScene's person-sized cylinder (3 m
// ahead) and a box of furniture 0.4-0.7 m to its right, 1 m tall: a
// candidate of its own whose centroid is nearer the person than 0.8 m.
TEST(RejectorTraining, PixelLabelsMakeNegativesOfTheBackgroundBesidePeople) {
  const float h = 1.2f, pitch = 10.0f;
  RgbdFrame f = constructed::floorScene(h, pitch, true);
  f.color = Image<Rgb8>(f.camera.width, f.camera.height, Rgb8{120, 110, 100});
  Image<std::int8_t> labels(f.camera.width, f.camera.height, std::int8_t(sim::kRoom));
  const constructed::LevelBox box{0.4f, 0.7f, h - 1.0f, h, 3.0f, 3.3f};
  for (int y = 0; y < f.camera.height; ++y)
    for (int x = 0; x < f.camera.width; ++x) {
      const auto [rx, ly, lz] = constructed::levelRay(f, x, y, pitch);
      float& d = f.depthM.at(x, y);
      const float tb = constructed::enterBox(rx, ly, lz, box);
      const float tc = constructed::enterCylinder(rx, ly, lz, 0, 3.0f, 0.25f, h - 1.7f, h);
      if (tb < (d > 0 ? d : 1e9f))
        d = tb, labels.at(x, y) = sim::kFurniture, f.color.at(x, y) = Rgb8{90, 60, 40};
      else if (tc < 1e8f && tc <= d + 1e-4f)
        labels.at(x, y) = 0;
    }
  // The person's truth: the cylinder's middle, in the camera's frame (the
  // level frame turned back by the pitch).
  const float p = pitch * float(M_PI) / 180.0f, ly = h - 0.85f, lz = 2.9f;
  f.truth = std::vector<PersonTruth>{
      {1,
       {},
       {0.0, ly * std::cos(p) - lz * std::sin(p), ly * std::sin(p) + lz * std::cos(p)},
       1.0}};
  RejectorTraining o;
  o.every = 1;
  auto collect = [&](const PixelLabels& pixels) {
    OneFrameSource source(f, "constructed");
    RejectorSamples samples;
    collectRejectorSamples(source, o, samples, pixels);
    return samples;
  };
  const RejectorSamples plain = collect({});
  int calls = 0;
  const RejectorSamples labelled = collect([&] {
    ++calls;
    return &labels;
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(plain.positives, 1);
  EXPECT_EQ(plain.negativesBesidePeople, 0);
  EXPECT_GE(plain.ignored, 1);  // the box
  EXPECT_EQ(labelled.positives, 1);
  EXPECT_EQ(labelled.negativesBesidePeople, plain.ignored);
  EXPECT_EQ(labelled.negatives, plain.negatives + labelled.negativesBesidePeople);
  EXPECT_EQ(labelled.ignored, 0);
  // Labels that show a person everywhere leave it out, as without labels.
  const Image<std::int8_t> everyone(f.camera.width, f.camera.height, std::int8_t(0));
  const RejectorSamples people = collect([&] { return &everyone; });
  EXPECT_EQ(people.negativesBesidePeople, 0);
  EXPECT_EQ(people.ignored, plain.ignored);
}
