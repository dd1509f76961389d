// The baseline localizer's sliding-window model: its training windows, its
// training, the models it can be given, and a model trained here finding
// people on a scene it never saw.
#include <gtest/gtest.h>

#include <fstream>

#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/window_training.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/sources/simulator.hpp"
#include "error_of.hpp"
#include "near_person.hpp"
#include "one_frame_source.hpp"
#include "temp_dir.hpp"

using namespace adhuc;
using namespace adhuc::localization;

namespace {

sim::SceneSimulator seededShortScene(std::uint64_t seed) {
  auto cfg = sim::SimConfig::preset("paper");
  cfg.rounds = 1;
  cfg.roundSeconds = 2.0;
  return sim::SceneSimulator(cfg, seed);
}

}  // namespace

TEST(WindowTraining, APersonFillsTheWindowsMiddleAtTheModelsFraction) {
  // A 40x96 red person on grey, well inside the frame: in the 64x128 window
  // it spans 96 of 128 rows (0.75), centred, with grey above and below.
  Image<Rgb8> color(320, 240, Rgb8{128, 128, 128});
  const Rect box{140, 60, 40, 96};
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) color.at(x, y) = Rgb8{200, 0, 0};
  const Image<Rgb8> w = personWindow(color, box, 0.75f);
  ASSERT_EQ(w.width(), 64);
  ASSERT_EQ(w.height(), 128);
  EXPECT_EQ(w.at(32, 64), (Rgb8{200, 0, 0}));
  EXPECT_EQ(w.at(32, 17), (Rgb8{200, 0, 0}));
  EXPECT_EQ(w.at(32, 110), (Rgb8{200, 0, 0}));
  EXPECT_EQ(w.at(32, 14), (Rgb8{128, 128, 128}));
  EXPECT_EQ(w.at(32, 113), (Rgb8{128, 128, 128}));
  EXPECT_EQ(w.at(2, 64), (Rgb8{128, 128, 128}));  // the context beside the person
  // At the frame's edge its pixels are repeated: still a full window.
  const Image<Rgb8> edge = personWindow(color, Rect{0, 0, 40, 96}, 0.75f);
  ASSERT_EQ(edge.width(), 64);
  EXPECT_EQ(edge.at(0, 0), (Rgb8{128, 128, 128}));
  EXPECT_TRUE(personWindow(color, Rect{0, 0, 0, 10}, 0.75f).empty());
}

TEST(WindowTraining, CollectsMirroredPeopleAndNegativesOffThemDeterministically) {
  WindowTraining o;
  o.every = 10;
  WindowSamples a, b;
  auto s1 = seededShortScene(21), s2 = seededShortScene(21);
  collectWindowSamples(s1, o, a);
  collectWindowSamples(s2, o, b);
  EXPECT_GT(a.frames, 5);
  EXPECT_GT(a.positives, 10);
  EXPECT_EQ(a.positives % 2, 0);  // each person also mirrored
  EXPECT_EQ(a.negatives, a.frames * o.randomNegativesPerFrame);
  EXPECT_EQ(a.hardNegatives, 0);
  ASSERT_EQ(a.x.size(), std::size_t(a.positives + a.negatives));
  for (const auto& x : a.x) ASSERT_EQ(x.size(), 3780u);  // 64x128 Dalal-Triggs
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
}

// Constructed frames: a textured wall 5 m away and, 3 m away, figures of a
// person's shape (head, torso, two legs; 150-300 px tall) at random places,
// each with its box and centre as ground truth: what the sliding windows
// must learn from a few frames and then find in a frame they never saw.
struct Figures final : FrameSource {
  int frames;
  std::uint64_t seed;
  CameraIntrinsics cam;
  int n = 0;
  Figures(int count, std::uint64_t s) : frames(count), seed(s) {}
  std::string name() const override { return "figures"; }
  const CameraIntrinsics& camera() const override { return cam; }

  std::uint64_t next64() {
    std::uint64_t z = (seed += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  int uniform(int lo, int hi) { return lo + int(next64() % std::uint64_t(hi - lo + 1)); }

 protected:
  std::optional<RgbdFrame> read() override {
    if (n >= frames) return std::nullopt;
    RgbdFrame f;
    f.index = n++;
    f.timestampS = double(f.index) / cam.fps;
    f.camera = cam;
    f.color = Image<Rgb8>(cam.width, cam.height);
    f.depthM = Image<float>(cam.width, cam.height, 5.0f);
    // The wall: 8x8 tiles of random grey with streaks, so that it has edges.
    for (int y = 0; y < cam.height; y += 8)
      for (int x = 0; x < cam.width; x += 8) {
        const auto g = std::uint8_t(uniform(90, 190));
        const bool streak = uniform(0, 5) == 0;
        for (int v = y; v < y + 8; ++v)
          for (int u = x; u < x + 8; ++u)
            f.color.at(u, v) = streak && u == x ? Rgb8{40, 40, 40} : Rgb8{g, g, g};
      }
    std::vector<PersonTruth> truth;
    const int count = uniform(1, 2);
    for (int k = 0; k < count; ++k) {
      const int h = uniform(150, 300), w = h * 2 / 5;
      const int x0 = k == 0 ? uniform(20, cam.width / 2 - w - 10)
                            : uniform(cam.width / 2 + 10, cam.width - w - 20);
      const int y0 = uniform(20, cam.height - h - 20);
      auto paint = [&](int u, int v) {
        f.color.at(u, v) = Rgb8{30, 50, 140};
        f.depthM.at(u, v) = 3.0f;
      };
      const int r = h / 10, cx = x0 + w / 2;
      for (int v = y0; v < y0 + h; ++v)
        for (int u = x0; u < x0 + w; ++u) {
          const int dy = v - (y0 + r), dx = u - cx;
          const bool head = dx * dx + dy * dy <= r * r;
          const bool torso = v >= y0 + 2 * r && v < y0 + h * 3 / 5 && std::abs(dx) < w / 2;
          const bool legs = v >= y0 + h * 3 / 5 && std::abs(dx) > w / 12 && std::abs(dx) < w / 3;
          if (head || torso || legs) paint(u, v);
        }
      PersonTruth t;
      t.id = k + 1;
      t.box = {x0, y0, w, h};
      t.center = {(cx - cam.cx) * 3.0 / cam.fx, (y0 + h / 2 - cam.cy) * 3.0 / cam.fy, 3.0};
      t.visible = 1.0;
      truth.push_back(t);
    }
    f.truth = std::move(truth);
    return f;
  }
};

TEST(WindowTraining, ATrainedModelFindsFiguresInAFrameItNeverSaw) {
  WindowTraining o;
  o.every = 1;
  WindowSamples samples;
  Figures first(30, 1);
  collectWindowSamples(first, o, samples);
  const HogModel firstModel = trainWindowModel(samples, o, "first");
  Figures second(30, 1);  // the same frames, mined with the first model
  collectWindowSamples(second, o, samples, &firstModel);
  EXPECT_GT(samples.hardNegatives, 0);
  EXPECT_EQ(samples.negatives, 30 * o.randomNegativesPerFrame + samples.hardNegatives);
  const HogModel model = trainWindowModel(samples, o, "test");
  EXPECT_EQ(model.weights.size(), model.featureCount());
  EXPECT_FALSE(model.window.maskBackground);
  EXPECT_EQ(model.threshold, 0.0f);

  BaselineLocalizer::Parameters bp;
  bp.model = std::make_shared<const HogModel>(model);
  BaselineLocalizer baseline(bp);
  EXPECT_EQ(baseline.model().name, "test");
  Figures unseen(10, 99);
  int people = 0, found = 0, reports = 0, right = 0;
  while (auto f = unseen.next()) {
    const auto r = baseline.localize(*f);
    for (const auto& t : *f->truth) {
      ++people;
      bool hit = false;
      for (const auto& c : r.people) hit = hit || nearPerson(c, t);
      found += hit;
    }
    for (const auto& c : r.people) {
      ++reports;
      bool onSomeone = false;
      for (const auto& t : *f->truth) onSomeone = onSomeone || nearPerson(c, t);
      right += onSomeone;
    }
  }
  EXPECT_GE(found, people * 9 / 10) << found << " of " << people;
  EXPECT_GE(right, reports * 9 / 10) << right << " of " << reports;
  // A model that has not learnt (no weights) finds nothing there.
  HogModel blank = model;
  std::fill(blank.weights.begin(), blank.weights.end(), 0.0f);
  blank.bias = -1;
  bp.model = std::make_shared<const HogModel>(blank);
  Figures again(10, 99);
  BaselineLocalizer none(bp);
  while (auto f = again.next()) EXPECT_TRUE(none.localize(*f).people.empty());
}

TEST(WindowTraining, BadInputIsRefusedByName) {
  WindowTraining o;
  OneFrameSource noTruth;
  noTruth.f.depthM = Image<float>(640, 480, 2.0f);
  noTruth.f.color = Image<Rgb8>(640, 480);
  WindowSamples s;
  std::string e = errorOf([&] { collectWindowSamples(noTruth, o, s); });
  EXPECT_NE(e.find("one-frame: frame 0: truth"), std::string::npos) << e;
  OneFrameSource depthOnly;
  depthOnly.f.depthM = Image<float>(640, 480, 2.0f);
  depthOnly.f.truth = std::vector<PersonTruth>{};
  e = errorOf([&] { collectWindowSamples(depthOnly, o, s); });
  EXPECT_NE(e.find("one-frame: frame 0: color"), std::string::npos) << e;
  e = errorOf([&] { trainWindowModel(WindowSamples{}, o, "none"); });
  EXPECT_NE(e.find("needs positive and negative windows"), std::string::npos) << e;

  e = errorOf([] { windowModelFromSpec("pcl:x.yaml"); });
  EXPECT_NE(e.find("expected sim, opencv or a file"), std::string::npos) << e;
  // A rejector's model (a masked window) is not a sliding-window model.
  TempDir dir;
  const auto rejector = dir.path / "rejector.json";
  HogModel::simDefault()->save(rejector);
  e = errorOf([&] { windowModelFromSpec(rejector.string()); });
  EXPECT_NE(e.find("rejector.json: window: not a sliding-window model"), std::string::npos) << e;
  e = errorOf([&] { windowModelFromSpec((dir.path / "missing.json").string()); });
  EXPECT_NE(e.find("missing.json"), std::string::npos) << e;

  // A metric window is a rejector's too; a file without a name is named by its path.
  HogModel metric = *windowModelFromSpec("sim");
  metric.window.metresTall = 2.4f;
  metric.save(dir.path / "metric.json");
  e = errorOf([&] { windowModelFromSpec((dir.path / "metric.json").string()); });
  EXPECT_NE(e.find("metric.json: window: not a sliding-window model"), std::string::npos) << e;
  HogModel unnamed = *windowModelFromSpec("sim");
  unnamed.name = "";
  unnamed.gammaCorrection = true;
  unnamed.save(dir.path / "unnamed.json");
  const auto back = windowModelFromSpec((dir.path / "unnamed.json").string());
  EXPECT_EQ(back->name, (dir.path / "unnamed.json").string());
  EXPECT_TRUE(back->gammaCorrection);  // saved and read back
  // OpenCV's weights run with the gamma correction they were trained with;
  // the engine's own models without it.
  EXPECT_TRUE(windowModelFromSpec("opencv")->gammaCorrection);
  EXPECT_FALSE(windowModelFromSpec("sim")->gammaCorrection);
  EXPECT_FALSE(HogModel::openCvPedestrian().gammaCorrection);  // the rejector's, as measured

  EXPECT_EQ(windowModelFromSpec("sim")->featureCount(), 3780u);
  EXPECT_EQ(windowModelFromSpec("opencv")->weights.size(), 3780u);
  EXPECT_FALSE(windowModelFromSpec("opencv")->window.maskBackground);
  EXPECT_EQ(BaselineLocalizer().model().name, simWindowModel()->name);
}
