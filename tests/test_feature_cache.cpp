// The feature cache (recognition/feature_cache.hpp): what it stores comes
// back exactly; a cache of another collection, a changed input or a damaged
// file is refused by name; shards partition the sequences; and a model
// trained from a cache filled shard by shard, resumed after a partial run,
// is the one-process model byte for byte (on real UTD-MHAD clips).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "adhuc/adhuc.hpp"
#include "adhuc/kernel_abi.h"
#include "error_of.hpp"
#include "file_bytes.hpp"
#include "localization/fnv1a.hpp"
#include "shared_data.hpp"
#include "temp_dir.hpp"

using namespace adhuc;
using recognition::CachedSequence;
using recognition::FeatureCache;

namespace {

void writeFile(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// A collection key as train makes it for AdHuC with the paper's parameters.
recognition::CollectionKey adhucKey(std::int64_t maxFrames = -1) {
  recognition::TrainingParameters p;
  p.pipeline.localizer = localization::LocalizerKind::AdHuC;
  const auto pp = recognition::collectionParameters(p.pipeline, recognition::untrainedModel(p));
  return recognition::collectionKey(pp, maxFrames);
}

SequenceOpener namedSequence(const std::string& name, const std::string& identity) {
  return {name, armi::Split::Train, std::nullopt, [] { return std::unique_ptr<FrameSource>(); },
          identity, /*group=*/""};
}

// Two instances, one matched with three descriptors, one never matched.
CachedSequence someCollection(const std::string& sequence) {
  CachedSequence c;
  c.stats = {120, 987.25, 3};
  recognition::Instance a;
  a.sequence = sequence;
  a.person = 2;
  a.activity = "wave";
  a.start = 10;
  a.end = 70;
  a.track = 5;
  for (int r = 0; r < 3; ++r) {
    std::vector<std::uint16_t> row(static_cast<std::size_t>(description::kDescriptorLength));
    for (std::size_t k = 0; k < row.size(); ++k) row[k] = std::uint16_t((r * 7919 + k * 31) % (ADHUC_MAX_WORD_VALUE + 1));
    a.descriptors.addQuantized(row);
    a.channels.push_back(0);  // AdHuC has one histogram channel
    a.places.push_back({11 + r, 100 + r, 200 - r});
  }
  recognition::Instance b;
  b.sequence = sequence;
  b.person = 3;
  b.activity = "clap";
  b.start = 0;
  b.end = 119;
  c.instances = {a, b};
  return c;
}

}  // namespace

TEST(FeatureCache, WhatIsStoredComesBackExactly) {
  TempDir tmp;
  const FeatureCache cache(tmp.path / "cache", adhucKey());
  const auto seq = namedSequence("sim:paper:7", "simulator preset paper seed 7");
  EXPECT_FALSE(cache.load(seq).has_value());
  const auto c = someCollection(seq.name);
  cache.store(seq, c);
  const auto back = cache.load(seq);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->stats.frames, 120);
  EXPECT_EQ(back->stats.pipelineMs, 987.25);
  EXPECT_EQ(back->stats.features, 3);
  ASSERT_EQ(back->instances.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &x = c.instances[i], &y = back->instances[i];
    EXPECT_EQ(y.sequence, x.sequence);
    EXPECT_EQ(y.split, armi::Split::Train);  // the sequence's, as opened
    EXPECT_EQ(y.person, x.person);
    EXPECT_EQ(y.activity, x.activity);
    EXPECT_EQ(y.start, x.start);
    EXPECT_EQ(y.end, x.end);
    EXPECT_EQ(y.track, x.track);
    EXPECT_EQ(y.descriptors.values(), x.descriptors.values());
    EXPECT_EQ(y.channels, x.channels);
    ASSERT_EQ(y.places.size(), x.places.size());
    for (std::size_t k = 0; k < x.places.size(); ++k) {
      EXPECT_EQ(y.places[k].frame, x.places[k].frame);
      EXPECT_EQ(y.places[k].x, x.places[k].x);
      EXPECT_EQ(y.places[k].y, x.places[k].y);
    }
  }
  // A folder named two ways is one input.
  std::filesystem::create_directories(tmp.path / "data" / "seq");
  EXPECT_EQ(cache.fileFor(namedSequence((tmp.path / "data" / "seq").string(), "x")),
            cache.fileFor(namedSequence((tmp.path / "data" / ".." / "data" / "seq").string(), "x")));
  // One file per sequence, named so that names with '/' and ':' stay apart.
  EXPECT_NE(cache.fileFor(seq), cache.fileFor(namedSequence("sim/paper/7", "x")));
  EXPECT_EQ(cache.fileFor(seq).parent_path(), tmp.path / "cache");
}

TEST(FeatureCache, AFolderOfAnotherCollectionIsRefusedNamingWhatDiffers) {
  TempDir tmp;
  const auto dir = tmp.path / "cache";
  { const FeatureCache made(dir, adhucKey()); }
  EXPECT_NO_THROW(FeatureCache(dir, adhucKey()));  // the same collection: reopened

  auto other = adhucKey();
  other.representation = "depth-cuboid";
  EXPECT_NE(errorOf([&] { FeatureCache(dir, other); }).find("adhuc representation, not depth-cuboid"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { FeatureCache(dir, adhucKey(150)); }).find("not 150"), std::string::npos);
  other = adhucKey();
  other.engine = "0123456789abcdef";
  EXPECT_NE(errorOf([&] { FeatureCache(dir, other); }).find("another build of the engine"),
            std::string::npos);

  recognition::TrainingParameters p;
  p.pipeline.localizer = localization::LocalizerKind::AdHuC;
  p.features.support.sigma0 = 48;
  p.pipeline.tracker.confirmFrames = 3;
  const auto pp = recognition::collectionParameters(p.pipeline, recognition::untrainedModel(p));
  const std::string e = errorOf([&] { FeatureCache(dir, recognition::collectionKey(pp, -1)); });
  EXPECT_NE(e.find("other parameters"), std::string::npos) << e;
  EXPECT_NE(e.find("features.sigma0 (8.0 against 48.0)"), std::string::npos) << e;
  EXPECT_NE(e.find((dir / "cache.json").string()), std::string::npos) << e;

  writeFile(dir / "cache.json", "{\"format\": \"something else\"}");
  EXPECT_NE(errorOf([&] { FeatureCache(dir, adhucKey()); }).find("not a feature cache"),
            std::string::npos);
  writeFile(tmp.path / "file", "x");
  EXPECT_NE(errorOf([&] { FeatureCache(tmp.path / "file", adhucKey()); }).find("is a file"),
            std::string::npos);
}

TEST(FeatureCache, DamagedForeignOrStaleFilesAreRefusedByName) {
  TempDir tmp;
  const FeatureCache cache(tmp.path / "cache", adhucKey());
  const auto seq = namedSequence("a", "files 1 00000000000000aa");
  cache.store(seq, someCollection("a"));
  const auto file = cache.fileFor(seq);
  const std::string good = fileBytes(file);

  auto refusal = [&] { return errorOf([&] { cache.load(seq); }); };
  std::string bad = good;
  bad[bad.size() / 2] ^= 0x40;
  writeFile(file, bad);
  EXPECT_NE(refusal().find("checksum"), std::string::npos) << refusal();
  EXPECT_NE(refusal().find(file.string()), std::string::npos) << refusal();
  writeFile(file, good.substr(0, good.size() - 100));
  EXPECT_NE(refusal().find("checksum"), std::string::npos) << refusal();
  writeFile(file, good.substr(0, 5));
  EXPECT_NE(refusal().find("ends early"), std::string::npos) << refusal();
  writeFile(file, "");
  EXPECT_NE(refusal().find("ends early"), std::string::npos) << refusal();
  writeFile(file, good);
  EXPECT_TRUE(cache.load(seq).has_value());

  // The input changed since (another size or time), or another sequence's file.
  const std::string stale =
      errorOf([&] { cache.load(namedSequence("a", "files 1 00000000000000bb")); });
  EXPECT_NE(stale.find("has changed since"), std::string::npos) << stale;
  const auto b = namedSequence("b", "files 1 00000000000000aa");
  std::filesystem::copy_file(file, cache.fileFor(b));
  EXPECT_NE(errorOf([&] { cache.load(b); }).find("made for a, not b"), std::string::npos);

  // A live sensor has no identity to cache by.
  EXPECT_NE(errorOf([&] { cache.load(namedSequence("openni2", "")); }).find("no identity"),
            std::string::npos);
}

// A sequence file made by hand: the magic, a header, no instance, the checksum.
std::string handMadeFile(const std::string& header) {
  std::string b = "ADHUCFC1";
  const auto n = std::uint32_t(header.size());
  b.append(reinterpret_cast<const char*>(&n), 4);
  b += header;
  const std::uint32_t none = 0;
  b.append(reinterpret_cast<const char*>(&none), 4);
  adhuc::localization::detail::Fnv1a h;
  h.bytes(b);
  b.append(reinterpret_cast<const char*>(&h.h), 8);
  return b;
}

TEST(FeatureCache, HostileNumbersAndTypesAreDataErrorsNamingTheField) {
  TempDir tmp;
  const FeatureCache cache(tmp.path / "cache", adhucKey());
  const auto seq = namedSequence("a", "files 1 00000000000000aa");
  cache.store(seq, someCollection("a"));
  const std::string good = fileBytes(cache.fileFor(seq));
  std::uint32_t n;
  std::memcpy(&n, good.data() + 8, 4);
  auto header = nlohmann::json::parse(good.substr(12, n));
  writeFile(cache.fileFor(seq), handMadeFile(header.dump()));
  EXPECT_TRUE(cache.load(seq).has_value());
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"frames", 1e300},
                                                           {"frames", -1},
                                                           {"features", "many"},
                                                           {"pipeline_ms", -5.0},
                                                           {"sequence", 7},
                                                           {"key", nullptr}}) {
    auto bad = header;
    bad[field] = value;
    writeFile(cache.fileFor(seq), handMadeFile(bad.dump()));
    const std::string e = errorOf([&] { cache.load(seq); });
    EXPECT_NE(e.find("header." + field), std::string::npos) << field << ": " << e;
  }
  writeFile(cache.fileFor(seq), handMadeFile("[1, 2"));
  EXPECT_NE(errorOf([&] { cache.load(seq); }).find("not valid JSON"), std::string::npos);
  // A cache.json with fields of the wrong type is refused, not thrown through.
  auto manifest = nlohmann::json::parse(fileBytes(tmp.path / "cache" / "cache.json"));
  manifest["representation"] = 1;
  writeFile(tmp.path / "cache" / "cache.json", manifest.dump());
  EXPECT_NE(errorOf([&] { FeatureCache(tmp.path / "cache", adhucKey()); })
                .find("the (none) representation, not adhuc"),
            std::string::npos);
}

TEST(FeatureCache, AnInputsIdentityFollowsItsFiles) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/person.pcd");
  TempDir tmp;
  const auto copy = tmp.path / "one.pcd";
  std::filesystem::copy_file(sharedData("pcl/person.pcd"), copy);
  const std::string first = openSequences(copy.string()).at(0).identity;
  EXPECT_FALSE(first.empty());
  EXPECT_EQ(openSequences(copy.string()).at(0).identity, first);
  std::filesystem::last_write_time(copy, std::filesystem::last_write_time(copy) +
                                             std::chrono::seconds(5));
  EXPECT_NE(openSequences(copy.string()).at(0).identity, first);
  EXPECT_EQ(openSequences("sim:paper:3").at(0).identity, "simulator preset paper seed 3");
  EXPECT_TRUE(openSequences("openni2").at(0).identity.empty());
}

TEST(FeatureCache, ShardsPartitionTheSequencesTheSameWayEveryTime) {
  const auto all = openSequences("sim:paper:1-10");
  std::vector<std::string> seen;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto shard = recognition::shardOf(all, i, 3);
    for (std::size_t k = 0; k < shard.size(); ++k) {
      EXPECT_EQ(shard[k].name, all[i + 3 * k].name);
      seen.push_back(shard[k].name);
    }
  }
  std::sort(seen.begin(), seen.end());
  std::vector<std::string> names;
  for (const auto& s : all) names.push_back(s.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(seen, names);
  EXPECT_EQ(recognition::shardOf(all, 0, 20).size(), 1u);
  EXPECT_TRUE(recognition::shardOf(all, 15, 20).empty());
  EXPECT_THROW(recognition::shardOf(all, 3, 3), InvalidArgument);
  EXPECT_THROW(recognition::shardOf(all, 0, 0), InvalidArgument);
}

// Real depth clips (UTD-MHAD actions 1-3, subjects 1 and 2): extraction in
// two shards, the second after a partial run of the whole, then training
// and evaluation from the cache, against the same in one process.
TEST(FeatureCache, ShardedResumedExtractionTrainsTheOneProcessModelByteForByte) {
  ADHUC_REQUIRE_SHARED_DATA("utd-mhad-a1-a13/Depth/a1_s1_t1_depth.mat");
  TempDir tmp;
  const auto clips = tmp.path / "clips";
  std::filesystem::create_directories(clips);
  for (int a = 1; a <= 3; ++a)
    for (int s = 1; s <= 2; ++s)
      for (int t = 1; t <= 2; ++t) {
        const std::string f = "a" + std::to_string(a) + "_s" + std::to_string(s) + "_t" +
                              std::to_string(t) + "_depth.mat";
        std::filesystem::create_symlink(sharedData("utd-mhad-a1-a13/Depth/" + f), clips / f);
      }
  utd::SubjectSplit split;
  split.train = {1};
  split.test = {2};
  utd::importDataset(clips, tmp.path / "utd", {}, split);
  const std::string source = (tmp.path / "utd").string();
  const auto device = DeviceSelection::fromEnvironment();

  recognition::TrainingParameters p;
  p.name = "cache test";
  p.codebook.words = 16;
  p.codebook.samples = 500;
  p.pipeline.localizer = localization::LocalizerKind::AdHuC;
  const auto train = openSequences(source, armi::Split::Train);
  const auto direct = recognition::train(device, train, p);
  direct.save(tmp.path / "direct.json");

  const auto collection =
      recognition::collectionParameters(p.pipeline, recognition::untrainedModel(p));
  const auto cache = tmp.path / "cache";
  const auto all = openSequences(source);
  ASSERT_EQ(all.size(), 12u);
  auto c = recognition::fillFeatureCache(device, recognition::shardOf(all, 0, 2), collection, -1,
                                         0, cache);
  EXPECT_EQ(c.extracted, 6u);
  EXPECT_EQ(c.fromCache, 0u);
  // A job killed after part of its share: only what is missing is run again.
  std::filesystem::remove(FeatureCache(cache, recognition::collectionKey(collection, -1))
                              .fileFor(all[2]));
  c = recognition::fillFeatureCache(device, all, collection, -1, 0, cache);
  EXPECT_EQ(c.extracted, 7u);
  EXPECT_EQ(c.fromCache, 5u);

  p.featureCache = cache;
  recognition::TrainingSummary summary;
  const auto cached = recognition::train(device, train, p, {}, &summary);
  cached.save(tmp.path / "cached.json");
  EXPECT_GT(summary.descriptors, 0);
  EXPECT_EQ(summary.fromCache, 6u);  // every training sequence read, none run
  EXPECT_EQ(summary.extracted, 0u);
  EXPECT_EQ(fileBytes(tmp.path / "direct.json"), fileBytes(tmp.path / "cached.json"));

  const auto test = openSequences(source, armi::Split::Test);
  const auto e1 = recognition::evaluate(device, test, direct, {}, -1, 0);
  const auto e2 = recognition::evaluate(device, test, direct, {}, -1, 0, {}, cache);
  EXPECT_EQ(e1.correct, e2.correct);
  EXPECT_EQ(e1.counted, e2.counted);
  ASSERT_EQ(e1.outcomes.size(), e2.outcomes.size());
  for (std::size_t i = 0; i < e1.outcomes.size(); ++i)
    EXPECT_EQ(e1.outcomes[i].predicted, e2.outcomes[i].predicted) << e1.outcomes[i].key();

  // The temporal pyramid from the same cache: two levels alone, then the
  // choice between one and two by cross-validation (ties: one).
  p.temporalLevels = {2};
  const auto pyramid = recognition::train(device, train, p);
  EXPECT_EQ(pyramid.temporalLevels, 2);
  EXPECT_EQ(pyramid.histogramBins(), 16 * 3);
  EXPECT_EQ(pyramid.codebook.words.values(), cached.codebook.words.values());
  const auto e3 = recognition::evaluate(device, test, pyramid, {}, -1, 0, {}, cache);
  EXPECT_EQ(e3.counted, e1.counted);
  p.temporalLevels = {2, 1};
  const auto chosen = recognition::train(device, train, p);
  const bool pyramidBetter = pyramid.crossValidationAccuracy > cached.crossValidationAccuracy;
  EXPECT_EQ(chosen.temporalLevels, pyramidBetter ? 2 : 1);
  EXPECT_EQ(chosen.crossValidationAccuracy,
            std::max(pyramid.crossValidationAccuracy, cached.crossValidationAccuracy));
  p.temporalLevels = {};  // nothing to choose from: refused before any sequence is read
  EXPECT_THROW(recognition::untrainedModel(p), InvalidArgument);
  p.temporalLevels = {1};

  // A model whose people the baseline found does not read AdHuC's cache.
  p.pipeline.localizer = localization::LocalizerKind::Baseline;
  const std::string refused = errorOf([&] { recognition::train(device, train, p); });
  EXPECT_NE(refused.find("other parameters: localizer (\"adhuc\" against \"baseline\")"),
            std::string::npos)
      << refused;
}
