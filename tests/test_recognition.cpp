// Recognition (METHOD.md sec. 5): the codebook, histograms, the chi-squared
// kernel, the one-vs-all SVMs and the model file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "adhuc/backend.hpp"
#include "adhuc/evaluation/paired_comparison.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/sources/frame_source.hpp"
#include "temp_dir.hpp"

using namespace adhuc;
using namespace adhuc::recognition;

namespace {

// `perCluster` descriptors around each of `centres` (dims 8), well apart.
DescriptorMatrix clusters(int perCluster, const std::vector<int>& centres, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  DescriptorMatrix m(8);
  std::vector<std::uint16_t> row(8);
  for (int i = 0; i < perCluster; ++i)
    for (const int c : centres) {
      for (auto& v : row) v = std::uint16_t(c + int(rng() % 21) - 10);
      m.addQuantized(row);
    }
  return m;
}

}  // namespace

TEST(Codebook, KMeansFindsSeparatedClustersAndIsTheSameOnEveryBackend) {
  const DescriptorMatrix x = clusters(40, {100, 500, 900}, 3);
  auto cpu = makeCpuReferenceBackend();
  CodebookParameters p;
  p.words = 3;
  p.seed = 11;
  const Codebook a = trainCodebook(*cpu, x, p);
  const auto words = assignWords(*cpu, x, a);
  // Each cluster's descriptors share one word, and the three words differ.
  for (int i = 0; i < x.rows(); ++i) EXPECT_EQ(words[std::size_t(i)], words[std::size_t(i % 3)]);
  EXPECT_NE(words[0], words[1]);
  EXPECT_NE(words[1], words[2]);
  EXPECT_NE(words[0], words[2]);
  EXPECT_EQ(a.changed, 0) << "converged";
  // Deterministic for a seed, and the same on the device.
  EXPECT_EQ(trainCodebook(*cpu, x, p).words.values(), a.words.values());
  auto fast = makeBackend(DeviceSelection::parse("auto"));
  EXPECT_EQ(trainCodebook(*fast, x, p).words.values(), a.words.values()) << fast->description();
  p.words = 1000;
  EXPECT_THROW(trainCodebook(*cpu, x, p), InvalidArgument);  // fewer descriptors than words
}

// A stream encodes each frame's few descriptors against one codebook: the
// device keeps the codebook between calls (per generation) and must still
// answer exactly what the reference does, also after the codebook changes.
TEST(Codebook, FrameByFrameEncodingMatchesTheReferenceAcrossCalls) {
  auto cpu = makeCpuReferenceBackend();
  auto fast = makeBackend(DeviceSelection::parse("auto"));
  const DescriptorMatrix x = clusters(30, {100, 300, 500, 700, 900}, 5);
  CodebookParameters p;
  p.words = 40;
  p.seed = 3;
  Codebook book = trainCodebook(*cpu, x, p);
  for (int call = 0; call < 6; ++call) {
    if (call == 3) book = trainCodebook(*cpu, x, {.words = 25, .seed = 9});  // a new codebook
    const DescriptorMatrix frame = clusters(1 + call, {200 + 100 * call, 850}, 40 + call);
    EXPECT_EQ(assignWords(*fast, frame, book), assignWords(*cpu, frame, book))
        << "call " << call << ", " << fast->description();
  }
}

TEST(Codebook, QuantizationAndHistograms) {
  EXPECT_EQ(quantizeDescriptorValue(0.0f), 0);
  EXPECT_EQ(quantizeDescriptorValue(-1.0f), 0);
  EXPECT_EQ(quantizeDescriptorValue(1.0f), 256);     // Q8
  EXPECT_EQ(quantizeDescriptorValue(100.0f), 1000);  // saturates
  const std::vector<int> w{0, 2, 2, 3};
  const auto h = wordHistogram(w, 4);
  EXPECT_FLOAT_EQ(h[0], 0.25f);
  EXPECT_FLOAT_EQ(h[1], 0.0f);
  EXPECT_FLOAT_EQ(h[2], 0.5f);
  EXPECT_EQ(wordHistogram({}, 4), std::vector<float>(4, 0.0f));
  EXPECT_THROW(wordHistogram(std::vector<int>{4}, 4), InvalidArgument);
  // Channels (DLMC-STIP's depth layers): channel c's words in bins
  // [4 c, 4 c + 4), one sum over all of them.
  const std::vector<int> c{0, 3, 3, 1};
  const auto layered = wordHistogram(w, c, 4, 4);
  ASSERT_EQ(layered.size(), 16u);
  std::vector<float> expected(16, 0.0f);
  expected[0] = 0.25f, expected[14] = 0.5f, expected[7] = 0.25f;
  EXPECT_EQ(layered, expected);
  EXPECT_EQ(wordHistogram(w, std::vector<int>(4, 0), 4, 1), h);  // one channel: the plain one
  EXPECT_THROW(wordHistogram(w, std::vector<int>{0, 4, 0, 0}, 4, 4), InvalidArgument);
  EXPECT_THROW(wordHistogram(w, std::vector<int>{0, -1, 0, 0}, 4, 4), InvalidArgument);
  EXPECT_THROW(wordHistogram(w, std::vector<int>{0, 0}, 4, 4), InvalidArgument);
  EXPECT_THROW(wordHistogram(w, c, 4, 0), InvalidArgument);
  DescriptorMatrix m(3);
  EXPECT_THROW(m.add(std::vector<float>{1, 2}), InvalidArgument);
}

// The temporal pyramid (an option; one level is the paper's bag): the same
// words in the opposite order are one bag but two pyramids.
TEST(Codebook, TemporalPyramidKeepsTheOrderOfMotion) {
  EXPECT_EQ(temporalCells(1), 1);
  EXPECT_EQ(temporalCells(3), 7);
  EXPECT_THROW(temporalCells(0), InvalidArgument);
  EXPECT_THROW(temporalCells(kMaxTemporalLevels + 1), InvalidArgument);
  const std::vector<int> words{0, 0, 1, 1}, channels(4, 0);
  const std::vector<std::int64_t> forward{10, 11, 18, 19}, backward{19, 18, 11, 10};
  const auto one = pyramidHistogram(words, channels, forward, 2, 1, 1);
  EXPECT_EQ(one, wordHistogram(words, 2));
  EXPECT_EQ(pyramidHistogram(words, channels, backward, 2, 1, 1), one);
  // Two levels: [level 0 | first half | second half], 2 words each, / (4 x 2).
  const auto f = pyramidHistogram(words, channels, forward, 2, 1, 2);
  const auto b = pyramidHistogram(words, channels, backward, 2, 1, 2);
  EXPECT_EQ(f, (std::vector<float>{0.25f, 0.25f, 0.25f, 0.0f, 0.0f, 0.25f}));
  EXPECT_EQ(b, (std::vector<float>{0.25f, 0.25f, 0.0f, 0.25f, 0.25f, 0.0f}));
  // The cells cut the words' own span, first to last frame inclusive (10 frames
  // here): frame 14 is in the first half, 15 in the second; three levels.
  const std::vector<std::int64_t> edges{10, 14, 15, 19};
  const auto e = pyramidHistogram(words, channels, edges, 2, 1, 3);
  ASSERT_EQ(e.size(), 14u);
  const float q = 1.0f / 12.0f;
  EXPECT_EQ(e, (std::vector<float>{2 * q, 2 * q,               // level 0
                                   2 * q, 0, 0, 2 * q,         // halves
                                   q, 0, q, 0, 0, q, 0, q}));  // quarters
  double level2 = 0;
  for (std::size_t i = 6; i < 14; ++i) level2 += e[i];
  EXPECT_NEAR(level2, 1.0 / 3.0, 1e-6);
  // Channels sit inside each cell's block; a single frame is one cell.
  const auto c = pyramidHistogram(words, std::vector<int>{0, 1, 0, 1},
                                  std::vector<std::int64_t>(4, 7), 2, 2, 2);
  ASSERT_EQ(c.size(), 12u);
  EXPECT_EQ(c[0], 0.125f);  // cell 0, channel 0, word 0
  EXPECT_EQ(c[4], 0.125f);  // cell 1 (first half), channel 0, word 0
  EXPECT_EQ(c[8], 0.0f);    // cell 2: nothing
  EXPECT_EQ(pyramidHistogram({}, {}, {}, 2, 1, 2), std::vector<float>(6, 0.0f));
  EXPECT_THROW(pyramidHistogram(words, channels, std::vector<std::int64_t>{1, 2}, 2, 1, 2),
               InvalidArgument);
  EXPECT_THROW(pyramidHistogram(words, channels, forward, 2, 1, 0), InvalidArgument);
}

TEST(ChiSquared, ByHandAndAsAKernel) {
  Image<float> a(3, 1), b(3, 1);
  a.at(0, 0) = 0.5f, a.at(1, 0) = 0.5f;
  b.at(0, 0) = 1.0f;
  const auto d = chiSquaredReference({a, b});
  // (0.5 - 1)^2 / 1.5 + 0.5^2 / 0.5 + (empty bin) = 1/6 + 1/2
  EXPECT_NEAR(d.at(0, 0), 2.0 / 3.0, 1e-6);
  EXPECT_EQ(chiSquaredReference({a, a}).at(0, 0), 0.0f);
  EXPECT_NEAR(chiSquaredKernel(d, 1.5).at(0, 0), std::exp(-1.0), 1e-6);
  Image<float> bad(3, 1, -1.0f);
  EXPECT_THROW(chiSquaredReference({a, bad}), InvalidArgument);
  // One bad value among many, in either input, on every backend.
  const auto backend = makeBackend(DeviceSelection::parse("auto"));
  for (const float v :
       {-0.5f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
        -std::numeric_limits<float>::infinity()}) {
    Image<float> many(37, 5, 0.25f);
    many.at(29, 3) = v;
    const Image<float> good(37, 2, 0.5f);
    EXPECT_THROW(chiSquaredReference({many, good}), InvalidArgument) << v;
    EXPECT_THROW(chiSquaredReference({good, many}), InvalidArgument) << v;
    EXPECT_THROW(backend->chiSquaredDistances({good, many}), InvalidArgument) << v;
  }
  EXPECT_NO_THROW(chiSquaredReference({Image<float>(37, 5, FLT_MAX), Image<float>(37, 2, 0.0f)}));
}

namespace {

// Histograms of `classes` activities over 12 words: each class prefers its own words.
Image<float> toyHistograms(int perClass, int classes, std::vector<int>& labels,
                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < perClass; ++i)
    for (int c = 0; c < classes; ++c) {
      std::vector<int> words;
      for (int k = 0; k < 40; ++k)
        words.push_back(rng() % 4 == 0 ? int(rng() % 12) : (4 * c + int(rng() % 4)) % 12);
      rows.push_back(wordHistogram(words, 12));
      labels.push_back(c);
    }
  return histogramRows(rows, 12);
}

ActivityModel toyModel(Backend& backend) {
  ActivityModel m;
  m.name = "toy";
  m.activities = {"bend", "clap", "wave"};
  m.codebook.words = DescriptorMatrix(description::kDescriptorLength);
  std::vector<std::uint16_t> row(std::size_t(description::kDescriptorLength), 0);
  for (int w = 0; w < 12; ++w) {
    row[std::size_t(w)] = 100;
    m.codebook.words.addQuantized(row);
  }
  std::vector<int> labels;
  const Image<float> h = toyHistograms(20, 3, labels, 5);
  SvmParameters sp;
  sp.cGrid = {1.0, 10.0};
  sp.gammaScales = {0.5, 1.0};
  trainSvms(backend, m, h, labels, sp);
  return m;
}

}  // namespace

TEST(ActivitySvms, OneVsAllSeparatesActivitiesItWasNotTrainedOn) {
  auto backend = makeCpuReferenceBackend();
  const ActivityModel m = toyModel(*backend);
  EXPECT_EQ(m.svms.size(), 3u);
  EXPECT_GT(m.crossValidationAccuracy, 0.9);
  std::vector<int> labels;
  const Image<float> test = toyHistograms(10, 3, labels, 99);  // new draws
  const auto predicted = m.predict(*backend, test);
  int correct = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) correct += predicted[i] == labels[i];
  EXPECT_GE(correct, int(labels.size()) * 9 / 10) << correct << " of " << labels.size();
}

// Cross-validation by groups: with every instance twice, instance folds put
// each one's twin in training and score labels drawn at random near 1;
// folds that keep the twins together (one group each) score them near
// chance, as a new subject would see them.
TEST(ActivitySvms, CrossValidationKeepsAGroupInOneFold) {
  auto backend = makeCpuReferenceBackend();
  std::mt19937_64 rng(3);
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  std::vector<std::string> groups;
  for (int i = 0; i < 60; ++i) {
    std::vector<int> words;
    for (int k = 0; k < 30; ++k) words.push_back(int(rng() % 12));
    const int label = int(rng() % 3);
    for (int twin = 0; twin < 2; ++twin) {
      rows.push_back(wordHistogram(words, 12));
      labels.push_back(label);
      groups.push_back("pair " + std::to_string(i));
    }
  }
  const Image<float> h = histogramRows(rows, 12);
  SvmParameters sp;
  sp.cGrid = {1000.0};
  sp.gammaScales = {4.0};
  ActivityModel byInstance, byGroup;
  byInstance.activities = byGroup.activities = {"a", "b", "c"};
  trainSvms(*backend, byInstance, h, labels, sp);
  std::vector<std::string> lines;
  trainSvms(
      *backend, byGroup, h, labels, sp, [&](const std::string& l) { lines.push_back(l); }, groups);
  EXPECT_GT(byInstance.crossValidationAccuracy, 0.8);
  EXPECT_LT(byGroup.crossValidationAccuracy, 0.6);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0],
            "cross-validation: 5 folds over 60 groups (a group's instances never in two folds)");
  // Fewer groups than folds: one fold per group.
  std::vector<std::string> three;
  const std::vector<std::string> names{"g0", "g1", "g2"};
  for (std::size_t i = 0; i < groups.size(); ++i) three.push_back(names[i % 3]);
  lines.clear();
  trainSvms(
      *backend, byGroup, h, labels, sp, [&](const std::string& l) { lines.push_back(l); }, three);
  EXPECT_EQ(lines[0],
            "cross-validation: 3 folds over 3 groups (a group's instances never in two folds)");
  EXPECT_THROW(trainSvms(*backend, byGroup, h, labels, sp, {}, std::vector<std::string>(3, "g")),
               InvalidArgument);
  // One group: folds over its instances, as without groups, and said so.
  lines.clear();
  ActivityModel oneGroup = byInstance;
  trainSvms(
      *backend, oneGroup, h, labels, sp, [&](const std::string& l) { lines.push_back(l); },
      std::vector<std::string>(groups.size(), "everyone"));
  EXPECT_EQ(
      lines[0],
      "cross-validation: one group only (one subject or sequence): 5 folds over its instances");
  EXPECT_EQ(oneGroup.crossValidationAccuracy, byInstance.crossValidationAccuracy);
}

TEST(ActivityModelFile, RoundTripAndClearErrors) {
  auto backend = makeCpuReferenceBackend();
  const ActivityModel m = toyModel(*backend);
  TempDir dir;
  const auto file = dir.path / "m.json";
  m.save(file);
  const ActivityModel back = ActivityModel::load(file);
  EXPECT_EQ(back.activities, m.activities);
  EXPECT_EQ(back.codebook.words.values(), m.codebook.words.values());
  EXPECT_EQ(back.gamma, m.gamma);
  std::vector<int> labels;
  const Image<float> test = toyHistograms(5, 3, labels, 7);
  EXPECT_EQ(back.predict(*backend, test), m.predict(*backend, test));

  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expectError = [&](const std::string& content, const std::string& needle) {
    const auto bad = dir.path / "bad.json";
    std::ofstream(bad) << content;
    try {
      ActivityModel::load(bad);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const DataError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(bad.string()), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  expectError(text.substr(0, text.size() / 2), "not a model file");  // truncated
  std::string other = text;
  other.replace(other.find("adhuc-activity-model/2"), 22, "adhuc-activity-model/0");
  expectError(other, "format 'adhuc-activity-model/0'");
  std::string noGamma = text;
  noGamma.replace(noGamma.find("\"gamma\""), 7, "\"gamme\"");
  expectError(noGamma, "missing field svm.gamma");
  std::string badWords = text;
  const auto at = badWords.find("values_u16_zlib_base64\":\"") + 25;
  badWords[at] = '!';
  expectError(badWords, "codebook.values_u16_zlib_base64: not base64");
  // Valid base64 of a damaged deflate stream (the zlib header's check bits).
  std::string badStream = text;
  badStream[at] = badStream[at] == 'e' ? 'f' : 'e';
  expectError(badStream, "codebook.values_u16_zlib_base64: not a zlib stream");
  // Sizes that disagree with the arrays: more instances than histograms stored.
  std::string moreInstances = text;
  const auto n = moreInstances.find("\"training_instances\":") + 21;
  moreInstances.insert(n, "1");
  expectError(moreInstances, "svm.training_histograms_f32_zlib_base64: inflates to");
  std::string hugeCount = text;
  hugeCount.insert(n, "999");
  expectError(hugeCount, "svm.training_histograms_f32_zlib_base64");
  EXPECT_THROW(ActivityModel::load(dir.path / "absent.json"), DataError);
  std::string badRepresentation = text;
  badRepresentation.replace(badRepresentation.find("\"representation\":\"adhuc\""), 24,
                            "\"representation\":\"hog3d\"");
  expectError(badRepresentation, "features.representation: unknown representation 'hog3d'");
  std::string badLocalizer = text;
  badLocalizer.replace(badLocalizer.find("\"localizer\":\"adhuc\""), 19, "\"localizer\":\"pcl\"");
  expectError(badLocalizer, "features.localizer: unknown localizer 'pcl' (known: adhuc, baseline)");
  // The representation a model was trained with, and who found its people,
  // come back with it.
  EXPECT_EQ(back.localizer, localization::LocalizerKind::AdHuC);
  ActivityModel cuboid = m;
  cuboid.representation = features::Representation::DepthCuboid;
  cuboid.localizer = localization::LocalizerKind::Baseline;
  cuboid.features.cuboidSideSigmas = 12.0;
  cuboid.save(dir.path / "cuboid.json");
  const ActivityModel cuboidBack = ActivityModel::load(dir.path / "cuboid.json");
  EXPECT_EQ(cuboidBack.representation, features::Representation::DepthCuboid);
  EXPECT_EQ(cuboidBack.localizer, localization::LocalizerKind::Baseline);
  EXPECT_EQ(cuboidBack.features.cuboidSideSigmas, 12.0);
  // The baseline's window model comes back by name; files from before it was
  // recorded used OpenCV's; a damaged one is named.
  EXPECT_EQ(cuboidBack.baselineModel, "opencv");  // none named: read as the older files
  cuboid.baselineModel = "sim-windows";
  cuboid.save(dir.path / "cuboid.json");
  EXPECT_EQ(ActivityModel::load(dir.path / "cuboid.json").baselineModel, "sim-windows");
  {
    nlohmann::json j;
    std::ifstream(dir.path / "cuboid.json") >> j;
    j["features"].erase("baseline_model");
    std::ofstream(dir.path / "old_baseline.json") << j.dump();
    EXPECT_EQ(ActivityModel::load(dir.path / "old_baseline.json").baselineModel, "opencv");
    j["features"]["baseline_model"] = 3;
    expectError(j.dump(), "features.baseline_model: expected a model's name");
  }
  // With it, what the windows compute: absent in older files (checked by
  // name alone), 16 hex digits or refused by name.
  EXPECT_EQ(cuboidBack.baselineModelFingerprint, "");
  cuboid.baselineModelFingerprint = "0123456789abcdef";
  cuboid.save(dir.path / "cuboid.json");
  EXPECT_EQ(ActivityModel::load(dir.path / "cuboid.json").baselineModelFingerprint,
            "0123456789abcdef");
  {
    nlohmann::json j;
    std::ifstream(dir.path / "cuboid.json") >> j;
    j["features"]["baseline_model_fingerprint"] = "0123";
    expectError(j.dump(), "features.baseline_model_fingerprint: expected 16 hex digits");
  }
  EXPECT_EQ(back.baselineModel, "");  // found by the engine's localizer: none
  // The cuboids' side: Dollar's 6 where a file predates it, refused out of range.
  EXPECT_EQ(back.features.cuboidSideSigmas, 6.0);
  std::string noSide = text;
  const auto side = noSide.find(",\"cuboid_side_sigmas\":6.0");
  ASSERT_NE(side, std::string::npos) << text.substr(0, 600);
  noSide.erase(side, 25);
  std::ofstream(dir.path / "old.json") << noSide;
  EXPECT_EQ(ActivityModel::load(dir.path / "old.json").features.cuboidSideSigmas, 6.0);
  std::string badSide = text;
  badSide.replace(badSide.find("\"cuboid_side_sigmas\":6.0"), 24, "\"cuboid_side_sigmas\":0.0");
  expectError(badSide, "features.cuboid_side_sigmas must be positive, got 0");
  // A cuboid model whose side is wider than HOG3D describes: the feature
  // stage's own limit, named with the file.
  nlohmann::json wideCuboid;
  std::ifstream(dir.path / "cuboid.json") >> wideCuboid;
  wideCuboid["features"]["cuboid_side_sigmas"] = 60.0;  // 300 px at sigma 5
  expectError(wideCuboid.dump(), "features: cuboid features: a cuboid of 300 pixels");
  // Harris3D's scales, k, threshold and volume: saved, back as saved; a file
  // from before they were recorded gets the values such models were trained with.
  ActivityModel harris = m;
  harris.representation = features::Representation::DepthHarris3D;
  harris.localizer = localization::LocalizerKind::Baseline;
  harris.features.harris3d.sigmaSq = 8.0;
  harris.features.harris3d.tauSq = 4.0;
  harris.features.harris3d.k = 0.004;
  harris.features.harris3d.threshold = 2e-14;
  harris.features.harris3dSideSigmas = 12.0;
  harris.features.harris3dFramesTaus = 6.0;
  harris.save(dir.path / "harris.json");
  const ActivityModel harrisBack = ActivityModel::load(dir.path / "harris.json");
  EXPECT_EQ(harrisBack.features.harris3d.sigmaSq, 8.0);
  EXPECT_EQ(harrisBack.features.harris3d.tauSq, 4.0);
  EXPECT_EQ(harrisBack.features.harris3d.s, 2.0);
  EXPECT_EQ(harrisBack.features.harris3d.k, 0.004);
  EXPECT_EQ(harrisBack.features.harris3d.threshold, 2e-14);
  EXPECT_EQ(harrisBack.features.harris3dSideSigmas, 12.0);
  EXPECT_EQ(harrisBack.features.harris3dFramesTaus, 6.0);
  nlohmann::json noHarris = nlohmann::json::parse(text);
  ASSERT_TRUE(noHarris["features"].contains("harris3d"));
  noHarris["features"].erase("harris3d");
  std::ofstream(dir.path / "no_harris.json") << noHarris.dump();
  const ActivityModel noHarrisBack = ActivityModel::load(dir.path / "no_harris.json");
  EXPECT_EQ(noHarrisBack.features.harris3d.sigmaSq, 4.0);
  EXPECT_EQ(noHarrisBack.features.harris3d.k, 0.005);
  EXPECT_EQ(noHarrisBack.features.harris3dSideSigmas, 18.0);
  EXPECT_EQ(noHarrisBack.features.harris3dFramesTaus, 8.0);
  nlohmann::json badHarris = nlohmann::json::parse(text);
  badHarris["features"]["harris3d"]["tau_sq"] = -1.0;
  expectError(badHarris.dump(), "features.harris3d.tau_sq must be positive, got -1");
  badHarris = nlohmann::json::parse(text);
  badHarris["features"]["harris3d"].erase("k");
  expectError(badHarris.dump(), "missing field features.harris3d.k");
  // A Harris3D model whose integration scale the detector refuses.
  nlohmann::json wideHarris = nlohmann::json::parse(text);
  wideHarris["features"]["representation"] = "depth-harris3d";
  wideHarris["features"]["harris3d"]["sigma_sq"] = 64.0;
  expectError(wideHarris.dump(), "features: harris3d: local or integration scales past 10 pixels");
  // DLMC-STIP's histograms have a bag of words per depth layer: 8 x 12 bins.
  ActivityModel dlmc = m;
  dlmc.representation = features::Representation::DlmcStip;
  EXPECT_EQ(dlmc.histogramChannels(), 8);
  EXPECT_EQ(dlmc.histogramBins(), 96);
  {
    std::vector<int> l;
    const Image<float> narrow = toyHistograms(20, 3, l, 5);
    Image<float> wide(96, narrow.height(), 0.0f);  // the words spread over layers 0 and 5
    for (int i = 0; i < narrow.height(); ++i)
      for (int b = 0; b < 12; ++b) wide.at(b + (b % 2 ? 60 : 0), i) = narrow.at(b, i);
    SvmParameters sp;
    sp.cGrid = {1.0};
    sp.gammaScales = {1.0};
    trainSvms(*backend, dlmc, wide, l, sp);
  }
  dlmc.save(dir.path / "dlmc.json");
  const ActivityModel dlmcBack = ActivityModel::load(dir.path / "dlmc.json");
  EXPECT_EQ(dlmcBack.representation, features::Representation::DlmcStip);
  EXPECT_EQ(dlmcBack.trainingHistograms.width(), 96);
  EXPECT_TRUE(
      std::ranges::equal(dlmcBack.trainingHistograms.pixels(), dlmc.trainingHistograms.pixels()));
  // Its histograms read as another representation's would not fill the rows.
  std::ifstream dlmcIn(dir.path / "dlmc.json");
  std::string dlmcText((std::istreambuf_iterator<char>(dlmcIn)), std::istreambuf_iterator<char>());
  dlmcText.replace(dlmcText.find("\"representation\":\"dlmc-stip\""), 28,
                   "\"representation\":\"dstip\"");
  expectError(dlmcText, "svm.training_histograms_f32_zlib_base64: inflates to");
  // Files written before the localizer was recorded: the engine's found them.
  nlohmann::json old = nlohmann::json::parse(text);
  old["features"].erase("localizer");
  std::ofstream(dir.path / "old.json") << old.dump();
  EXPECT_EQ(ActivityModel::load(dir.path / "old.json").localizer,
            localization::LocalizerKind::AdHuC);
}

// Table I's protocol: the paper's baseline localizer for the whole-frame
// representations, AdHuC's own for AdHuC and its ablations.
TEST(Representation, WholeFrameRepresentationsGetThePapersBaselineLocalizer) {
  using features::Representation;
  for (const auto r : features::allRepresentations()) {
    const bool wholeFrame = r == Representation::DepthCuboid || r == Representation::ColorCuboid ||
                            r == Representation::DepthHarris3D ||
                            r == Representation::ColorHarris3D ||
                            r == Representation::ColorDepth4dLst || r == Representation::Dstip ||
                            r == Representation::DlmcStip;
    EXPECT_EQ(features::representationIsWholeFrame(r), wholeFrame)
        << features::representationName(r);
    EXPECT_EQ(features::paperLocalizer(r), wholeFrame ? localization::LocalizerKind::Baseline
                                                      : localization::LocalizerKind::AdHuC)
        << features::representationName(r);
  }
  EXPECT_EQ(localization::localizerKindNamed("baseline"), localization::LocalizerKind::Baseline);
  EXPECT_THROW(localization::localizerKindNamed("hog"), InvalidArgument);
}

// Models written before the arrays were deflated still load, to the same model.
// Every number of a model file in its range (a NaN or a huge value would
// make scores NaN or infinite, and a NaN score the first activity's label):
// refused at load naming the field; a model damaged in memory makes an
// error, never a label.
// The temporal pyramid's levels come back with the model; files from before
// it read as the paper's one bag; a count out of range is refused by name.
TEST(ActivityModelFile, TemporalPyramidLevelsComeBackAndAreChecked) {
  auto backend = makeCpuReferenceBackend();
  const ActivityModel flat = toyModel(*backend);
  EXPECT_EQ(flat.temporalLevels, 1);
  EXPECT_EQ(flat.histogramBins(), 12);
  ActivityModel m = flat;
  m.temporalLevels = 2;
  ASSERT_EQ(m.histogramBins(), 36);
  // Every cell's block the flat histogram: each sums to 1, as a block may.
  const Image<float>& h = flat.trainingHistograms;
  Image<float> wide(36, h.height());
  std::vector<int> labels;
  for (int i = 0; i < h.height(); ++i) {
    for (int b = 0; b < 36; ++b) wide.at(b, i) = h.at(b % 12, i);
    labels.push_back(i % 3);  // toyHistograms' rows: class by class in turn
  }
  SvmParameters sp;
  sp.cGrid = {1.0};
  sp.gammaScales = {1.0};
  trainSvms(*backend, m, wide, labels, sp);
  TempDir dir;
  m.save(dir.path / "pyramid.json");
  const ActivityModel back = ActivityModel::load(dir.path / "pyramid.json");
  EXPECT_EQ(back.temporalLevels, 2);
  EXPECT_EQ(back.predict(*backend, wide), m.predict(*backend, wide));
  const std::vector<int> words{0, 5, 5, 11}, channels(4, 0);
  const std::vector<std::int64_t> frames{3, 4, 40, 41};
  EXPECT_EQ(back.histogram(words, channels, frames),
            pyramidHistogram(words, channels, frames, 12, 1, 2));
  nlohmann::json j;
  std::ifstream(dir.path / "pyramid.json") >> j;
  auto refused = [&](const nlohmann::json& value) {
    nlohmann::json bad = j;
    bad["histogram"]["temporal_levels"] = value;
    std::ofstream(dir.path / "bad.json") << bad.dump();
    try {
      ActivityModel::load(dir.path / "bad.json");
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const auto& v : {nlohmann::json(0), nlohmann::json(kMaxTemporalLevels + 1),
                        nlohmann::json("2"), nlohmann::json(1.5)})
    EXPECT_NE(
        refused(v).find("bad.json: histogram.temporal_levels: expected 1 to 4, got " + v.dump()),
        std::string::npos)
        << refused(v);
  // One level with the histograms of two: the sizes disagree, by name.
  EXPECT_NE(refused(1).find("svm.training_histograms_f32_zlib_base64"), std::string::npos);
  flat.save(dir.path / "flat.json");
  std::ifstream(dir.path / "flat.json") >> j;
  EXPECT_EQ(j["histogram"]["temporal_levels"], 1);
  j.erase("histogram");
  std::ofstream(dir.path / "old.json") << j.dump();
  EXPECT_EQ(ActivityModel::load(dir.path / "old.json").temporalLevels, 1);
}

TEST(ActivityModelFile, NumbersOutOfRangeAreRefusedAndNoNanBecomesALabel) {
  auto backend = makeCpuReferenceBackend();
  const ActivityModel m = toyModel(*backend);
  TempDir dir;
  auto expectRefused = [&](const ActivityModel& bad, const std::string& needle) {
    const auto file = dir.path / "bad.json";
    bad.save(file);
    try {
      ActivityModel::load(file);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  };
  ActivityModel bad = m;
  bad.trainingHistograms.at(3, 1) = std::numeric_limits<float>::quiet_NaN();
  expectRefused(bad, "svm.training_histograms: instance 1, bin 3 is nan");
  bad = m;
  bad.trainingHistograms.at(0, 0) = 7.0f;
  expectRefused(bad, "expected a fraction from 0 to 1");
  bad = m;
  bad.svms[1].rho = 1e300;
  expectRefused(bad, "svm.one_vs_all[1].rho is");
  bad = m;
  bad.svms[0].coefficients[0] = -std::numeric_limits<double>::max();
  expectRefused(bad, "svm.one_vs_all[0].coefficients[] is");
  bad = m;
  bad.gamma = 1e200;
  expectRefused(bad, "svm.gamma is");
  bad = m;
  bad.crossValidationAccuracy = 2.0;
  expectRefused(bad, "svm.cross_validation_accuracy is 2");
  bad = m;
  bad.activities = {"bend", "clap", "bend"};
  expectRefused(bad, "activities[2] 'bend' is named twice");
  bad = m;
  bad.activities[1].clear();
  expectRefused(bad, "activities[1] is empty");
  // In memory, past the load's checks: an error naming the activity.
  bad = m;
  bad.svms[2].rho = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> labels;
  const Image<float> test = toyHistograms(2, 3, labels, 7);
  try {
    bad.predict(*backend, test);
    ADD_FAILURE() << "a NaN decision value gave labels";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("activity wave's decision value is not finite"),
              std::string::npos)
        << e.what();
  }
}

TEST(ActivityModelFile, ReadsVersionOneFiles) {
  auto backend = makeCpuReferenceBackend();
  const ActivityModel m = toyModel(*backend);
  TempDir dir;
  m.save(dir.path / "v2.json");
  nlohmann::json doc;
  std::ifstream(dir.path / "v2.json") >> doc;
  auto base64 = [](const void* data, std::size_t bytes) {  // RFC 4648, padded
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const auto* p = static_cast<const unsigned char*>(data);
    std::string out;
    for (std::size_t i = 0; i < bytes; i += 3) {
      unsigned v = unsigned(p[i]) << 16;
      if (i + 1 < bytes) v |= unsigned(p[i + 1]) << 8;
      if (i + 2 < bytes) v |= p[i + 2];
      for (int k = 0; k < 4; ++k) out += k <= int(bytes - i) ? t[(v >> (18 - 6 * k)) & 63] : '=';
    }
    return out;
  };
  doc["format"] = "adhuc-activity-model/1";
  doc["codebook"].erase("values_u16_zlib_base64");
  doc["codebook"]["values_u16_base64"] =
      base64(m.codebook.words.values().data(), m.codebook.words.values().size() * 2);
  doc["svm"].erase("training_histograms_f32_zlib_base64");
  doc["svm"]["training_histograms_f32_base64"] =
      base64(m.trainingHistograms.data(), m.trainingHistograms.sizeBytes());
  std::ofstream(dir.path / "v1.json") << doc.dump();
  const ActivityModel v1 = ActivityModel::load(dir.path / "v1.json");
  EXPECT_EQ(v1.codebook.words.values(), m.codebook.words.values());
  EXPECT_TRUE(std::ranges::equal(v1.trainingHistograms.pixels(), m.trainingHistograms.pixels()));
  std::vector<int> labels;
  const Image<float> test = toyHistograms(5, 3, labels, 7);
  EXPECT_EQ(v1.predict(*backend, test), m.predict(*backend, test));
}

// McNemar's exact test against the binomial tail computed exactly (Python's
// fractions: 2 * sum_{i<=min(b,c)} C(b+c, i) / 2^(b+c), at most 1). The
// p-value is floating-point arithmetic (logs of factorials), so compared to
// a relative 1e-9, not exactly.
TEST(PairedComparison, McNemarsExactTestMatchesTheBinomialTail) {
  using adhuc::evaluation::mcnemarExactP;
  const struct {
    int b, c;
    double p;
  } cases[] = {{0, 0, 1.0},
               {1, 0, 1.0},
               {3, 1, 0.625},
               {10, 0, 0.001953125},
               {13, 3, 0.021270751953125},
               {5, 5, 1.0},
               {250, 247, 0.9285277644221462},
               {500, 400, 0.0009564441369189461},
               {97, 7, 2.253920747846914e-21}};
  for (const auto& k : cases) {
    EXPECT_NEAR(mcnemarExactP(k.b, k.c), k.p, 1e-9 * k.p) << k.b << " " << k.c;
    EXPECT_EQ(mcnemarExactP(k.b, k.c), mcnemarExactP(k.c, k.b)) << k.b << " " << k.c;
  }
  EXPECT_THROW(mcnemarExactP(-1, 2), InvalidArgument);
}

// Instances pair by key, whatever their order; those in one list only are
// left out; a key listed twice is refused by name.
TEST(PairedComparison, InstancesPairByKey) {
  using adhuc::evaluation::comparePaired;
  using adhuc::evaluation::ScoredInstance;
  const std::vector<ScoredInstance> a{{"s1/p0/10", true},
                                      {"s1/p1/10", true},
                                      {"s2/p0/0", false},
                                      {"s2/p1/0", true},
                                      {"s3/p0/5", true}};
  const std::vector<ScoredInstance> b{{"s2/p1/0", true},
                                      {"s2/p0/0", true},
                                      {"s1/p1/10", false},
                                      {"s1/p0/10", false},
                                      {"s9/p0/0", true}};
  const auto r = comparePaired(a, b);
  EXPECT_EQ(r.paired, 4);
  EXPECT_EQ(r.onlyFirst, 2);
  EXPECT_EQ(r.onlySecond, 1);
  EXPECT_EQ(r.p, adhuc::evaluation::mcnemarExactP(2, 1));
  const auto swapped = comparePaired(b, a);
  EXPECT_EQ(swapped.onlyFirst, 1);
  EXPECT_EQ(swapped.onlySecond, 2);
  try {
    comparePaired({{"x", true}, {"x", false}}, b);
    ADD_FAILURE() << "a repeated key was taken";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
  }
}
