#pragma once
// Training and evaluation on labelled sequences (METHOD.md sec. 5, the
// paper's Table I protocol; docs/recognition.md): every sequence runs the
// engine's Pipeline (its own localization, tracking and features), each
// (sequence, person, segment) becomes an instance with the features of the
// track matched to it, then a codebook and one-vs-all chi-squared SVMs are
// trained on the training instances, or a model is scored on the test ones.
// Sequences are shared among workers, each with its own Backend; results
// keep the sequences' order, so they do not depend on the number of workers.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/device.hpp"
#include "adhuc/pipeline.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/instances.hpp"
#include "adhuc/sources/open.hpp"

namespace adhuc::recognition {

// Progress reports; any may be empty. What a callback throws stops the work.
struct TrainingProgress {
  // Frames run so far over all sequences, and their total where the
  // sequences' lengths are known (0 otherwise), with the current sequence.
  std::function<void(std::int64_t done, std::int64_t total, const std::string& sequence)> frames;
  // The codebook's stages (trainCodebook's callback).
  std::function<void(const std::string& stage, int done, int total)> codebook;
  // Lines for a log: counts, the SVMs' cross-validation.
  std::function<void(const std::string& line)> log;
};

struct Collection {
  std::vector<Instance> instances;  // in the sequences' order
  CollectionStats stats;  // with the cache: as measured when each sequence was extracted
  int workers = 1;
  std::size_t fromCache = 0, extracted = 0;  // sequences read from the cache, and run
};

class FeatureCache;

// Every instance of `sequences` (at most `maxFrames` frames of each; < 0:
// all), each sequence on a fresh Pipeline(`parameters`) whose sourceFrames is
// the sequence's length. `trainedWith`: the model the instances are for; one
// trained on the baseline's people is refused at the first frame where the
// baseline would run with another window model (InvalidArgument naming the
// sequence and frame; with a cache, before any is read). `workers` 0: one
// per core. `cache` (recognition/feature_cache.hpp, made for these
// parameters): each sequence it holds is read from it, each it lacks is run
// and stored in it as soon as it is done.
Collection collect(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                   const PipelineParameters& parameters, std::int64_t maxFrames, unsigned workers,
                   const TrainingProgress& progress = {}, const ActivityModel* trainedWith = nullptr,
                   const FeatureCache* cache = nullptr);

// The pipeline that finds and describes the people of `model`'s instances:
// `p` with the model's localizer (unless `p` sets one), representation and
// feature parameters.
PipelineParameters collectionParameters(PipelineParameters p, const ActivityModel& model);

struct TrainingParameters {
  std::string name;  // the model's; empty: "trained on <source>" is the caller's to give
  features::Representation representation = features::Representation::AdHuC;
  // AdHuC's parameters (representationParameters adapts them to the
  // representation).
  features::HumanCenteredFeatures::Parameters features;
  // Who finds the people, and how (parameters.localizer unset: the engine's).
  PipelineParameters pipeline;
  CodebookParameters codebook;
  SvmParameters svm;
  // The temporal pyramid's levels to choose from (ActivityModel::temporalLevels):
  // each is cross-validated with the SVMs' grid on the training instances
  // (the same codebook and folds) and the most accurate kept, ties going to
  // fewer levels. {1}: the paper's one bag of words. Empty, or a count
  // outside 1 to kMaxTemporalLevels: InvalidArgument (untrainedModel).
  std::vector<int> temporalLevels{1};
  std::int64_t maxFrames = -1;  // per sequence
  unsigned workers = 0;         // 0: one per core
  // A feature cache folder (recognition/feature_cache.hpp): read where it
  // holds a sequence, filled where it does not. Unset: no cache.
  std::optional<std::filesystem::path> featureCache;
};

struct TrainingSummary {
  std::size_t instances = 0, used = 0, unmatched = 0, withoutFeatures = 0;
  int descriptors = 0;
  CollectionStats stats;
  int workers = 1;
  std::size_t fromCache = 0, extracted = 0;  // sequences (with TrainingParameters::featureCache)
};

// The model's fields before training (name, representation, localizer and
// its window model, feature parameters), checked: InvalidArgument for
// parameters the feature stage refuses, before any sequence is read.
ActivityModel untrainedModel(const TrainingParameters& p);

// Trains on the training instances of `sequences`: features, codebook,
// histograms, SVMs. DataError if fewer than two activities have features.
ActivityModel train(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                    const TrainingParameters& p, const TrainingProgress& progress = {},
                    TrainingSummary* summary = nullptr);

// One test instance as scored: who, when, the truth and the answer
// (empty: never matched to a track).
struct Outcome {
  std::string sequence;
  int person = 0;
  std::int64_t start = 0, end = 0;
  std::string truth, predicted;
  bool correct = false;
  // The same instance has the same key in every row of a run and in every
  // run over the same source (evaluation::comparePaired).
  std::string key() const;
};

struct Evaluation {
  std::vector<std::string> activities;                     // the model's
  std::map<std::string, std::pair<int, int>> perActivity;  // correct, total
  std::vector<std::vector<int>> confusion;  // truth x (predicted, then "never matched")
  int correct = 0, counted = 0, unmatched = 0, unknown = 0, workers = 1;
  double overall = 0, fps = 0, pipelineMsPerFrame = 0, classifyMs = 0;
  std::int64_t frames = 0;
  localization::LocalizerKind localizer = localization::LocalizerKind::AdHuC;
  std::vector<Outcome> outcomes;  // in the instances' order
};

// Runs `model` over the test instances of `sequences` as the engine runs:
// its own localization and tracking (parameters.localizer unset: the
// model's); instances never matched to a track count wrong, and so do those
// of activities the model does not know. `featureCache`: as
// TrainingParameters::featureCache (its fps then counts the time measured
// when each sequence was extracted).
Evaluation evaluate(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                    const ActivityModel& model, const PipelineParameters& parameters,
                    std::int64_t maxFrames = -1, unsigned workers = 0,
                    const TrainingProgress& progress = {},
                    const std::optional<std::filesystem::path>& featureCache = std::nullopt);

// Fills the feature cache `folder` with the collection of every sequence
// (`collection`: collectionParameters of the model to be trained; each
// sequence the folder already holds is checked and kept): `adhuc features
// --out DIR`, one shard of a job array (shardOf).
Collection fillFeatureCache(const DeviceSelection& device,
                            const std::vector<SequenceOpener>& sequences,
                            const PipelineParameters& collection, std::int64_t maxFrames,
                            unsigned workers, const std::filesystem::path& folder,
                            const TrainingProgress& progress = {});

}  // namespace adhuc::recognition
