// Training and evaluation on labelled sequences (recognition/training.hpp).
#include "adhuc/recognition/training.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "adhuc/backend.hpp"
#include "adhuc/error.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/recognition/chi_squared.hpp"
#include "adhuc/recognition/feature_cache.hpp"

namespace adhuc::recognition {

namespace {

std::int64_t knownFrames(const std::vector<SequenceOpener>& sequences, std::int64_t maxFrames) {
  std::int64_t total = 0;
  for (const auto& s : sequences)
    total += s.frames ? (maxFrames >= 0 ? std::min(*s.frames, maxFrames) : *s.frames) : 0;
  return total;
}

// The refusal of a model trained on the baseline's people at a frame where
// the baseline would run with another window model, naming the sequence.
std::function<void(const RgbdFrame&)> windowModelCheck(const ActivityModel* model,
                                                       const PipelineParameters& p,
                                                       const std::string& sequence) {
  if (!model) return {};
  const auto kind = p.localizer.value_or(model->localizer);
  if (kind != localization::LocalizerKind::Baseline) return {};
  const localization::BaselineLocalizer baseline(p.baseline);
  auto mismatch = windowModelMismatch(*model, baseline);
  if (!mismatch) return {};
  return [why = *mismatch, sequence](const RgbdFrame& f) {
    if (f.hasColor())
      throw InvalidArgument(why + " (" + sequence + " frame " + std::to_string(f.index) +
                            " has color, where the baseline runs)");
  };
}

}  // namespace

Collection collect(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                   const PipelineParameters& parameters, std::int64_t maxFrames, unsigned workers,
                   const TrainingProgress& progress, const ActivityModel* trainedWith,
                   const FeatureCache* cache) {
  const std::int64_t total = knownFrames(sequences, maxFrames);
  std::vector<std::vector<Instance>> parts(sequences.size());
  std::vector<CollectionStats> stats(sequences.size());
  std::vector<char> cached(sequences.size(), 0);
  std::atomic<std::size_t> next{0};
  std::atomic<std::int64_t> frames{0};
  std::mutex reporting;
  std::exception_ptr failure;
  // A cache holds no frames to find a color frame in: a window model
  // mismatch is refused before anything is read.
  if (cache && trainedWith &&
      parameters.localizer.value_or(trainedWith->localizer) == localization::LocalizerKind::Baseline)
    if (const auto why = windowModelMismatch(
            *trainedWith, localization::BaselineLocalizer(parameters.baseline)))
      throw InvalidArgument(*why + " (with the feature cache " + cache->folder().string() + ")");
  auto work = [&] {
    try {
      auto backend = makeBackend(device);
      for (std::size_t s; (s = next++) < sequences.size();) {
        const auto& seq = sequences[s];
        if (cache)
          if (auto hit = cache->load(seq)) {
            parts[s] = std::move(hit->instances);
            stats[s] = hit->stats;
            cached[s] = 1;
            const auto n = frames += hit->stats.frames;
            if (!progress.frames) continue;
            std::lock_guard lock(reporting);
            progress.frames(n, total, seq.name);
            continue;
          }
        PipelineParameters pp = parameters;
        pp.sourceFrames = seq.frames;
        const auto refuse = windowModelCheck(trainedWith, pp, seq.name);
        auto src = seq.open();
        parts[s] = collectInstances(*backend, *src, seq.name, seq.split, pp, maxFrames, stats[s],
                                    [&](const RgbdFrame& f) {
                                      if (refuse) refuse(f);
                                      const auto n = ++frames;
                                      if (!progress.frames) return;
                                      std::lock_guard lock(reporting);
                                      progress.frames(n, total, seq.name);
                                    });
        if (cache) cache->store(seq, {parts[s], stats[s]});
      }
    } catch (...) {
      std::lock_guard lock(reporting);
      if (!failure) failure = std::current_exception();
      next = sequences.size();
    }
  };
  const unsigned n = std::max(
      1u, std::min<unsigned>(workers ? workers : std::thread::hardware_concurrency(),
                             unsigned(sequences.size())));
  std::vector<std::thread> threads;
  for (unsigned w = 0; w < n; ++w) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  Collection c;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    for (auto& in : parts[s]) {
      in.group = sequences[s].group.empty() ? sequences[s].name : sequences[s].group;
      c.instances.push_back(std::move(in));
    }
    c.stats.frames += stats[s].frames;
    c.stats.pipelineMs += stats[s].pipelineMs;
    c.stats.features += stats[s].features;
    (cached[s] ? c.fromCache : c.extracted) += 1;
  }
  if (progress.frames) progress.frames(c.stats.frames, c.stats.frames, "");
  c.workers = int(n);
  return c;
}

ActivityModel untrainedModel(const TrainingParameters& p) {
  ActivityModel model;
  model.name = p.name;
  model.codebookParameters = p.codebook;
  model.representation = p.representation;
  model.localizer = p.pipeline.localizer.value_or(localization::LocalizerKind::AdHuC);
  if (model.localizer == localization::LocalizerKind::Baseline) {
    const localization::BaselineLocalizer baseline(p.pipeline.baseline);
    model.baselineModel = baseline.model().name;
    model.baselineModelFingerprint = baseline.model().fingerprint();
  }
  model.features = features::representationParameters(p.representation, p.features);
  // The stage's own checks (a cuboid wider than HOG3D describes, ...).
  features::PersonFeatures check(model.representation, model.features);
  if (p.temporalLevels.empty())
    throw InvalidArgument("training: no temporal pyramid levels to choose from");
  for (const int l : p.temporalLevels) (void)temporalCells(l);  // 1 to kMaxTemporalLevels
  return model;
}

PipelineParameters collectionParameters(PipelineParameters p, const ActivityModel& model) {
  p.localizer = p.localizer.value_or(model.localizer);
  p.representation = model.representation;
  p.features = model.features;
  p.extractFeatures = true;
  return p;
}

Collection fillFeatureCache(const DeviceSelection& device,
                            const std::vector<SequenceOpener>& sequences,
                            const PipelineParameters& collection, std::int64_t maxFrames,
                            unsigned workers, const std::filesystem::path& folder,
                            const TrainingProgress& progress) {
  const FeatureCache cache(folder, collectionKey(collection, maxFrames));
  return collect(device, sequences, collection, maxFrames, workers, progress, nullptr, &cache);
}

namespace {

std::vector<std::int64_t> framesOf(const Instance& in) {
  std::vector<std::int64_t> frames;
  frames.reserve(in.places.size());
  for (const auto& p : in.places) frames.push_back(p.frame);
  return frames;
}

std::vector<float> histogramOf(const std::vector<int>& words, const Instance& in,
                               const ActivityModel& model) {
  return model.histogram(words, in.channels, framesOf(in));
}

std::vector<float> histogramOf(Backend& backend, const Instance& in, const ActivityModel& model) {
  return histogramOf(assignWords(backend, in.descriptors, model.codebook), in, model);
}

// The SVMs trained on the histograms of each of `levels` (the temporal
// pyramid's candidates, ascending), the most accurate in cross-validation
// kept in `model`; the first of equals wins.
void trainChoosingLevels(Backend& backend, ActivityModel& model, std::vector<int> levels,
                         const std::vector<const Instance*>& used,
                         const std::vector<std::vector<int>>& words, const std::vector<int>& labels,
                         const SvmParameters& svm,
                         const std::function<void(const std::string&)>& log) {
  std::vector<std::string> groups;
  if (svm.foldsByGroup)
    for (const Instance* in : used) groups.push_back(in->group);  // set by collect
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());  // none: untrainedModel
  std::optional<ActivityModel> best;
  for (const int l : levels) {
    ActivityModel m = model;
    m.temporalLevels = l;
    std::vector<std::vector<float>> histograms;
    for (std::size_t i = 0; i < used.size(); ++i)
      histograms.push_back(histogramOf(words[i], *used[i], m));
    if (log && levels.size() > 1) log("temporal pyramid: " + std::to_string(l) + " level(s)");
    trainSvms(backend, m, histogramRows(histograms, m.histogramBins()), labels, svm, log, groups);
    if (log && levels.size() > 1)
      log("temporal pyramid: " + std::to_string(l) + " level(s), cross-validation accuracy " +
          std::to_string(m.crossValidationAccuracy));
    if (!best || m.crossValidationAccuracy > best->crossValidationAccuracy) best = std::move(m);
  }
  model = std::move(*best);
}

// The cache `folder` names for this collection, if any.
std::optional<FeatureCache> openCache(const std::optional<std::filesystem::path>& folder,
                                      const PipelineParameters& collection,
                                      std::int64_t maxFrames) {
  if (!folder) return std::nullopt;
  return FeatureCache(*folder, collectionKey(collection, maxFrames));
}

}  // namespace

ActivityModel train(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                    const TrainingParameters& p, const TrainingProgress& progress,
                    TrainingSummary* summary) {
  ActivityModel model = untrainedModel(p);
  auto backend = makeBackend(device);
  const PipelineParameters pp = collectionParameters(p.pipeline, model);
  const auto cache = openCache(p.featureCache, pp, p.maxFrames);
  const Collection c = collect(device, sequences, pp, p.maxFrames, p.workers, progress, nullptr,
                               cache ? &*cache : nullptr);
  std::set<std::string> activities;
  DescriptorMatrix all(description::kDescriptorLength);
  TrainingSummary s;
  s.instances = c.instances.size();
  s.stats = c.stats;
  s.workers = c.workers;
  s.fromCache = c.fromCache;
  s.extracted = c.extracted;
  for (const auto& in : c.instances) {
    if (in.track < 0) {
      ++s.unmatched;
      continue;
    }
    if (in.descriptors.rows() == 0) {
      ++s.withoutFeatures;
      continue;
    }
    activities.insert(in.activity);
    ++s.used;
    for (int r = 0; r < in.descriptors.rows(); ++r) all.addQuantized(in.descriptors.row(r));
  }
  s.descriptors = all.rows();
  if (summary) *summary = s;
  if (progress.log && cache)
    progress.log("train: " + std::to_string(s.fromCache) + " sequences read from the feature cache " +
                 cache->folder().string() + ", " + std::to_string(s.extracted) +
                 " extracted into it");
  if (progress.log)
    progress.log("train: " + std::to_string(s.instances) + " instances, " +
                 std::to_string(s.used) + " with features (" + std::to_string(s.unmatched) +
                 " never matched to a track, " + std::to_string(s.withoutFeatures) +
                 " matched without features), " + std::to_string(s.descriptors) + " descriptors");
  if (activities.size() < 2)
    throw DataError(model.name + ": fewer than two activities with features");
  model.activities.assign(activities.begin(), activities.end());
  model.codebook = trainCodebook(*backend, all, p.codebook, progress.codebook);
  if (progress.log)
    progress.log("codebook: " + std::to_string(model.codebook.words.rows()) + " words after " +
                 std::to_string(model.codebook.iterations) + " iterations (" +
                 std::to_string(model.codebook.changed) + " assignments changed in the last)");
  std::vector<const Instance*> used;
  std::vector<std::vector<int>> words;
  std::vector<int> labels;
  for (const auto& in : c.instances) {
    if (in.track < 0 || in.descriptors.rows() == 0) continue;
    used.push_back(&in);
    words.push_back(assignWords(*backend, in.descriptors, model.codebook));
    labels.push_back(int(std::find(model.activities.begin(), model.activities.end(), in.activity) -
                         model.activities.begin()));
  }
  trainChoosingLevels(*backend, model, p.temporalLevels, used, words, labels, p.svm, progress.log);
  return model;
}

std::string Outcome::key() const {
  return sequence + "/person " + std::to_string(person) + "/frames " + std::to_string(start) +
         "-" + std::to_string(end);
}

namespace {

void score(Evaluation& e, const std::vector<Instance>& instances,
           const std::vector<int>& predicted) {
  const auto& acts = e.activities;
  const int n = int(acts.size());
  e.confusion.assign(std::size_t(n), std::vector<int>(std::size_t(n) + 1, 0));
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const auto& in = instances[i];
    const auto it = std::find(acts.begin(), acts.end(), in.activity);
    if (it == acts.end()) ++e.unknown;  // an activity the model never learnt: always wrong
    const int truth = int(it - acts.begin());
    const bool ok = it != acts.end() && predicted[i] == truth;
    e.outcomes.push_back({in.sequence, in.person, in.start, in.end, in.activity,
                          predicted[i] < 0 ? std::string() : acts[std::size_t(predicted[i])], ok});
    auto& pa = e.perActivity[in.activity];
    pa.first += ok;
    pa.second += 1;
    e.correct += ok;
    ++e.counted;
    e.unmatched += in.track < 0;
    if (it != acts.end())
      e.confusion[std::size_t(truth)]
                 [predicted[i] < 0 ? std::size_t(n) : std::size_t(predicted[i])] += 1;
  }
  e.overall = e.counted ? double(e.correct) / double(e.counted) : 0.0;
}

}  // namespace

Evaluation evaluate(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                    const ActivityModel& model, const PipelineParameters& parameters,
                    std::int64_t maxFrames, unsigned workers, const TrainingProgress& progress,
                    const std::optional<std::filesystem::path>& featureCache) {
  auto backend = makeBackend(device);
  const PipelineParameters pp = collectionParameters(parameters, model);
  const auto cache = openCache(featureCache, pp, maxFrames);
  const Collection c =
      collect(device, sequences, pp, maxFrames, workers, progress, &model, cache ? &*cache : nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> histograms;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < c.instances.size(); ++i)
    if (c.instances[i].track >= 0) {
      histograms.push_back(histogramOf(*backend, c.instances[i], model));
      which.push_back(i);
    }
  std::vector<int> predicted(c.instances.size(), -1);
  if (!histograms.empty()) {
    const auto p = model.predict(*backend, histogramRows(histograms, model.histogramBins()));
    for (std::size_t k = 0; k < which.size(); ++k) predicted[which[k]] = p[k];
  }
  Evaluation e;
  e.localizer = *pp.localizer;
  e.classifyMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  e.activities = model.activities;
  score(e, c.instances, predicted);
  const double totalMs = c.stats.pipelineMs + e.classifyMs;
  e.fps = totalMs > 0 ? double(c.stats.frames) / (totalMs / 1000.0) : 0.0;
  e.frames = c.stats.frames;
  e.workers = c.workers;
  e.pipelineMsPerFrame = c.stats.frames ? c.stats.pipelineMs / double(c.stats.frames) : 0.0;
  return e;
}

}  // namespace adhuc::recognition
