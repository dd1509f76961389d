// adhuc train and adhuc eval: recognition end to end (METHOD.md sec. 5,
// docs/recognition.md). Both run the engine's own localization, tracking and
// features; instances take the features of the track matched to them.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "adhuc/adhuc.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/instances.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

namespace adhuc::cli {

namespace fs = std::filesystem;
using recognition::Instance;

namespace {

// A progress bar on stderr, redrawn in place at most ~10 times a second on
// a terminal; elsewhere (a log, a batch job's output) a line every 10 s.
class ProgressBar {
 public:
  explicit ProgressBar(std::string what) : what_(std::move(what)), terminal_(::isatty(2) == 1) {}
  void show(std::int64_t done, std::int64_t total, const std::string& note = {}) {
    const auto now = std::chrono::steady_clock::now();
    const bool finished = total > 0 && done >= total;
    // Without a total (sources that do not know their length) every call is
    // "not done yet".
    const auto period = terminal_ ? std::chrono::milliseconds(100) : std::chrono::seconds(10);
    if (!finished && now - last_ < period) return;
    if (!terminal_ && finished && done == lastDone_) return;
    last_ = now;
    lastDone_ = done;
    const int width = 30;
    const int filled = total > 0 ? int(width * std::min(done, total) / total) : 0;
    std::cerr << (terminal_ ? "\r" : "") << what_ << " ["
              << std::string(std::size_t(filled), '#') << std::string(std::size_t(width - filled), ' ')
              << "] " << done;
    if (total > 0) std::cerr << "/" << total;
    if (!note.empty()) std::cerr << " " << note;
    std::cerr << (terminal_ ? "   " : "") << std::flush;
    if (finished || !terminal_) std::cerr << "\n";
  }
  bool open() const { return terminal_; }

 private:
  std::string what_;
  bool terminal_;
  std::chrono::steady_clock::time_point last_{};
  std::int64_t lastDone_ = -1;
};

// Who finds the people a representation's features are taken from: the
// engine's localizer unless --localizer says baseline, or paper (Table I's
// protocol: the whole-frame representations get the baseline).
localization::LocalizerKind localizerFor(const PipelineOptions& o, features::Representation r) {
  if (o.paperLocalizers) return features::paperLocalizer(r);
  return o.baseline ? localization::LocalizerKind::Baseline : localization::LocalizerKind::AdHuC;
}

std::string localizerLine(localization::LocalizerKind k) {
  return k == localization::LocalizerKind::Baseline
             ? "people found by the baseline HOG sliding windows (the engine's localizer on "
               "depth-only frames)"
             : "people found by the engine's localizer";
}

struct TrainOptions {
  features::Representation representation = features::Representation::AdHuC;
  std::optional<double> delta;
  std::optional<double> sigma0;
  std::optional<double> cuboidSideSigmas;
  std::optional<double> harrisSideSigmas;
  recognition::CodebookParameters codebook;
  recognition::SvmParameters svm;
  unsigned workers = 0;  // 0: one per core
  std::string name;
  std::optional<fs::path> featureCache;  // --features DIR (recognition/feature_cache.hpp)
  std::vector<int> temporalLevels{1};    // --temporal-pyramid L[,L...]
};

// The library's progress reports as bars and lines on stderr.
struct Bars {
  ProgressBar frames{"features"}, seeding{"codebook: k-means++ seeding"},
      lloyd{"codebook: k-means iterations"};
  bool barOpen = false;
  recognition::TrainingProgress progress() {
    recognition::TrainingProgress p;
    p.frames = [this](std::int64_t done, std::int64_t total, const std::string& sequence) {
      frames.show(done, total, sequence);
    };
    p.codebook = [this](const std::string& stage, int done, int total) {
      auto& bar = stage == "seeding" ? seeding : lloyd;
      bar.show(done, total);
      barOpen = bar.open() && done < total;  // k-means may converge before its last iteration
    };
    p.log = [this](const std::string& line) {
      std::cerr << (barOpen ? "\n" : "") << line << "\n";
      barOpen = false;
    };
    return p;
  }
};

// The training recipe's parameters for the options, checked (usage errors
// name the option) before any sequence is read.
recognition::TrainingParameters trainingParameters(const PipelineOptions& o, const TrainOptions& t,
                                                   const std::string& source) {
  recognition::TrainingParameters p;
  p.name = t.name.empty() ? "trained on " + source : t.name;
  p.representation = t.representation;
  p.pipeline = pipelineParameters(o, /*localization=*/false);
  p.pipeline.localizer = localizerFor(o, t.representation);
  p.codebook = t.codebook;
  p.svm = t.svm;
  p.maxFrames = o.maxFrames;
  p.workers = t.workers;
  p.featureCache = t.featureCache;
  p.temporalLevels = t.temporalLevels;
  p.features = features::representationParameters(t.representation, p.features);
  if (t.delta) {
    if (!(*t.delta > 0.0) || *t.delta > 8.0) usageError("train: --delta must be in (0, 8] metres");
    p.features.detection.deltaM = *t.delta;
  }
  if (t.sigma0) {
    if (!(*t.sigma0 > 0.0) || *t.sigma0 > 64.0) usageError("train: --sigma0 must be in (0, 64]");
    p.features.support.sigma0 = *t.sigma0;
  }
  if (t.cuboidSideSigmas) {
    if (!features::representationUsesCuboidSide(t.representation))
      usageError("train: --cuboid-side is for depth-cuboid, color-cuboid and 4d-lst");
    if (!(*t.cuboidSideSigmas > 0.0)) usageError("train: --cuboid-side must be positive");
    p.features.cuboidSideSigmas = *t.cuboidSideSigmas;
  }
  if (t.harrisSideSigmas) {
    if (!features::representationUsesHarrisSide(t.representation))
      usageError("train: --harris-side is for depth-harris3d, color-harris3d and dlmc-stip");
    if (!(*t.harrisSideSigmas > 0.0)) usageError("train: --harris-side must be positive");
    p.features.harris3dSideSigmas = *t.harrisSideSigmas;
  }
  // The stage's own checks (a cuboid wider than HOG3D describes, ...).
  try {
    recognition::untrainedModel(p);
  } catch (const InvalidArgument& e) {
    usageError(std::string("train: ") + e.what());
  }
  return p;
}

// Trains a model on `sequences` (their training instances) with the
// library's recipe; progress and the chosen parameters on stderr.
recognition::ActivityModel trainModel(const DeviceSelection& device,
                                      const std::vector<SequenceOpener>& sequences,
                                      const PipelineOptions& o, const TrainOptions& t,
                                      const std::string& source, double& minutes) {
  const auto p = trainingParameters(o, t, source);
  std::cerr << "train: " << features::representationName(t.representation) << " features, "
            << localizerLine(*p.pipeline.localizer) << ", " << makeBackend(device)->description()
            << "\n";
  const auto started = std::chrono::steady_clock::now();
  if (p.featureCache)
    std::cerr << "train: feature cache " << p.featureCache->string()
              << " (sequences it holds are read, the others extracted into it)\n";
  Bars bars;
  auto model = recognition::train(device, sequences, p, bars.progress());
  minutes =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() / 60.0;
  return model;
}

// A trainer's options; returns false if `a` is not one.
bool trainOption(const std::vector<std::string>& args, std::size_t& i, TrainOptions& t,
                 const std::string& cmd) {
  const std::string& a = args[i];
  auto value = [&]() -> const std::string& {
    if (i + 1 >= args.size()) usageError(cmd + ": " + a + " needs a value");
    return args[++i];
  };
  if (a == "--name")
    t.name = value();
  else if (a == "--workers")
    t.workers = unsigned(parseNumber(a, value(), 1, 64));
  else if (a == "--words")
    t.codebook.words = int(parseNumber(a, value(), 2, 100000));
  else if (a == "--samples")
    t.codebook.samples = int(parseNumber(a, value(), 1, 100000000));
  else if (a == "--iterations")
    t.codebook.maxIterations = int(parseNumber(a, value(), 1, 1000));
  else if (a == "--seed")
    t.codebook.seed = t.svm.seed = parseNumber(a, value(), 0, kNoLimit);
  else if (a == "--delta")  // the pass-through half-width, metres (paper: 0.25)
    t.delta = parseReal(cmd + ": " + a, value());
  else if (a == "--sigma0")  // eq. (11)'s description scale (paper: 8)
    t.sigma0 = parseReal(cmd + ": " + a, value());
  else if (a == "--cuboid-side")  // the whole-frame cuboids' side in sigmas (Dollar: 6)
    t.cuboidSideSigmas = parseReal(cmd + ": " + a, value());
  else if (a == "--harris-side")  // Harris3D's descriptor side in sigma_l (Laptev et al.: 18)
    t.harrisSideSigmas = parseReal(cmd + ": " + a, value());
  else if (a == "--features")  // a feature cache folder (docs/cluster.md)
    t.featureCache = fs::path(value());
  else if (a == "--folds-by") {  // cross-validation's folds: group (default) or instance
    const std::string& v = value();
    if (v != "group" && v != "instance")
      usageError(cmd +
                 ": --folds-by is group (a subject's or sequence's instances in one fold) "
                 "or instance");
    t.svm.foldsByGroup = v == "group";
  } else if (a == "--temporal-pyramid") {  // levels to choose from by cross-validation
    t.temporalLevels.clear();
    std::stringstream list(value());
    for (std::string item; std::getline(list, item, ',');)
      t.temporalLevels.push_back(int(parseNumber(a, item, 1, recognition::kMaxTemporalLevels)));
  } else
    return false;
  return true;
}

// "I/N" with 0 <= I < N.
std::pair<std::size_t, std::size_t> parseShard(const std::string& cmd, const std::string& v) {
  const std::size_t slash = v.find('/');
  if (slash == std::string::npos) usageError(cmd + ": --shard needs I/N (I from 0 to N-1)");
  const auto count = std::size_t(parseNumber("--shard", v.substr(slash + 1), 1, 100000));
  const auto index = std::size_t(parseNumber("--shard", v.substr(0, slash), 0, 100000));
  if (index >= count) usageError(cmd + ": --shard " + v + ": I must be below N (I from 0)");
  return {index, count};
}

}  // namespace

int cmdTrain(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;
  o.split = armi::Split::Train;
  std::string source, out;
  TrainOptions t;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "train") || trainOption(args, i, t, "train")) continue;
    const std::string& a = args[i];
    if ((a == "-o" || a == "--out") && i + 1 < args.size())
      out = args[++i];
    else if (a == "--representation" && i + 1 < args.size())
      t.representation = features::representationNamed(args[++i]);
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("train: unknown option '" + a + "'");
  }
  if (source.empty() || out.empty()) usageError("train: needs a source and -o MODEL");
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("train: '" + source + "' holds no sequence");
  double minutes = 0;
  const auto model = trainModel(device, sequences, o, t, source, minutes);
  model.save(out);
  std::cerr << "train: wrote " << out << ": " << model.activities.size() << " activities, gamma "
            << model.gamma << ", C " << model.c << ", cross-validation accuracy "
            << model.crossValidationAccuracy << "; " << std::fixed << std::setprecision(1)
            << minutes << " min";
  if (model.temporalLevels > 1 || t.temporalLevels.size() > 1)
    std::cerr << "; temporal pyramid: " << model.temporalLevels << " level(s)";
  std::cerr << "\n";
  return 0;
}

// What train and eval with the same options read: with --split, that
// split; without, the training sequences train takes and the test sequences
// eval takes (--sequences N: the first N of each), in the source's order.
std::vector<SequenceOpener> cachedSequences(const std::string& source, const PipelineOptions& o) {
  if (o.split) return limit(openSequences(source, o.split), o);
  auto all = openSequences(source);
  const std::size_t most = o.maxSequences ? o.maxSequences : all.size();
  std::size_t train = 0, test = 0;  // taken so far of each split's list
  std::vector<SequenceOpener> out;
  for (auto& s : all) {
    // One without a split is in both lists, as openSequences keeps it for either.
    const bool inTrain = !s.split || *s.split == armi::Split::Train;
    const bool inTest = !s.split || *s.split == armi::Split::Test;
    const bool forTrain = inTrain && train++ < most;
    const bool forTest = inTest && test++ < most;
    if (forTrain || forTest) out.push_back(std::move(s));
  }
  return out;
}

// adhuc features SOURCE --representation NAME --out DIR [--shard I/N]: the
// feature cache of every sequence (docs/cluster.md), as train collects it.
int cmdFeatureCache(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;  // every split: train and eval both read the cache
  std::string source, out;
  TrainOptions t;
  std::optional<std::pair<std::size_t, std::size_t>> shard;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "features")) continue;
    const std::string& a = args[i];
    const bool featureOption = a == "--workers" || a == "--delta" || a == "--sigma0" ||
                               a == "--cuboid-side" || a == "--harris-side";
    if (featureOption && trainOption(args, i, t, "features")) continue;
    if ((a == "-o" || a == "--out") && i + 1 < args.size())
      out = args[++i];
    else if (a == "--representation" && i + 1 < args.size())
      t.representation = features::representationNamed(args[++i]);
    else if (a == "--shard" && i + 1 < args.size())
      shard = parseShard("features", args[++i]);
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("features: unknown option '" + a + "' (with --representation: a feature cache)");
  }
  if (source.empty() || out.empty())
    usageError("features: a feature cache needs a source and --out DIR");
  if (o.paperLocalizers)
    usageError("features: --localizer paper is for compare; a cache holds one representation");
  auto sequences = cachedSequences(source, o);
  if (sequences.empty()) usageError("features: '" + source + "' holds no sequence");
  const std::size_t all = sequences.size();
  if (shard) sequences = recognition::shardOf(sequences, shard->first, shard->second);
  const auto p = trainingParameters(o, t, source);
  const auto collection =
      recognition::collectionParameters(p.pipeline, recognition::untrainedModel(p));
  std::cerr << "features: " << features::representationName(t.representation) << " into " << out
            << ", " << sequences.size() << " of " << all << " sequences";
  if (shard) std::cerr << " (shard " << shard->first << "/" << shard->second << ")";
  std::cerr << ", " << localizerLine(*collection.localizer) << ", "
            << makeBackend(device)->description() << "\n";
  const auto started = std::chrono::steady_clock::now();
  Bars bars;
  const auto c = recognition::fillFeatureCache(device, sequences, collection, o.maxFrames,
                                               t.workers, out, bars.progress());
  std::int64_t descriptors = 0;
  for (const auto& in : c.instances) descriptors += in.descriptors.rows();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cerr << "features: " << c.extracted << " sequences extracted, " << c.fromCache
            << " already in the cache; " << c.instances.size() << " instances, " << descriptors
            << " descriptors, " << c.stats.frames << " frames; " << std::fixed
            << std::setprecision(1) << s << " s on " << c.workers << " worker(s)\n";
  return 0;
}

namespace {

using recognition::Evaluation;
using recognition::Outcome;

std::vector<evaluation::ScoredInstance> scored(const Evaluation& e) {
  std::vector<evaluation::ScoredInstance> s;
  for (const auto& o : e.outcomes) s.push_back({o.key(), o.correct});
  return s;
}

nlohmann::json outcomesJson(const Evaluation& e) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& o : e.outcomes)
    list.push_back({{"sequence", o.sequence},
                    {"person", o.person},
                    {"start", o.start},
                    {"end", o.end},
                    {"truth", o.truth},
                    {"predicted", o.predicted.empty() ? nullptr : nlohmann::json(o.predicted)},
                    {"correct", o.correct}});
  return list;
}

// Runs `model` over the test instances of `sequences` with the library's
// recipe (people found as for training unless --localizer says otherwise).
Evaluation evaluate(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                    const PipelineOptions& o, const recognition::ActivityModel& model,
                    unsigned workers, const std::optional<fs::path>& featureCache) {
  PipelineParameters pp = pipelineParameters(o, /*localization=*/false);
  if (o.localizerGiven) pp.localizer = localizerFor(o, model.representation);
  std::cerr << "eval: " << features::representationName(model.representation) << " features, "
            << localizerLine(pp.localizer.value_or(model.localizer)) << ", "
            << makeBackend(device)->description() << "\n";
  if (featureCache)
    std::cerr << "eval: feature cache " << featureCache->string()
              << " (its frame rates are those measured when each sequence was extracted)\n";
  Bars bars;
  return recognition::evaluate(device, sequences, model, pp, o.maxFrames, workers, bars.progress(),
                               featureCache);
}

// Accuracy per activity of `columns` (null where no test instance had it).
nlohmann::json perActivityJson(const Evaluation& e, const std::vector<std::string>& columns) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& a : columns) {
    const auto it = e.perActivity.find(a);
    if (it == e.perActivity.end() || it->second.second == 0)
      per[a] = nullptr;
    else
      per[a] = double(it->second.first) / double(it->second.second);
  }
  return per;
}

std::string tableHeader(const std::vector<std::string>& columns) {
  std::ostringstream md;
  md << "| approach |";
  for (const auto& a : columns) md << " " << a << " |";
  md << " overall | frame rate |\n|---|";
  for (std::size_t k = 0; k < columns.size(); ++k) md << "---|";
  md << "---|---|\n";
  return md.str();
}

std::string tableRow(const std::string& name, const Evaluation& e,
                     const std::vector<std::string>& columns) {
  std::ostringstream md;
  md << std::fixed << std::setprecision(1) << "| " << name << " |";
  const nlohmann::json per = perActivityJson(e, columns);
  for (const auto& a : columns)
    if (per[a].is_null())
      md << " - |";
    else
      md << " " << 100.0 * per[a].get<double>() << " |";
  md << " " << 100.0 * e.overall << " | " << std::setprecision(2) << e.fps << " Hz |\n";
  return md.str();
}

std::string approachName(features::Representation r) {
  return r == features::Representation::AdHuC ? std::string("AdHuC (this engine)")
                                              : features::representationName(r);
}

}  // namespace

int cmdEval(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;
  o.split = armi::Split::Test;
  std::string source, modelFile, jsonOut, confusionOut;
  unsigned workers = 0;  // 0: one per core
  std::optional<fs::path> featureCache;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "eval")) continue;
    const std::string& a = args[i];
    if (a == "--workers" && i + 1 < args.size())
      workers = unsigned(parseNumber(a, args[++i], 1, 64));
    else if (a == "--features" && i + 1 < args.size())
      featureCache = fs::path(args[++i]);
    else if ((a == "--model" || a == "--json" || a == "--confusion") && i + 1 < args.size())
      (a == "--model" ? modelFile : a == "--json" ? jsonOut : confusionOut) = args[++i];
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("eval: unknown option '" + a + "'");
  }
  if (source.empty() || modelFile.empty()) usageError("eval: needs a source and --model MODEL");
  const auto model = recognition::ActivityModel::load(modelFile);
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("eval: '" + source + "' holds no sequence");
  const Evaluation e = evaluate(device, sequences, o, model, workers, featureCache);
  const auto& acts = model.activities;
  const int n = int(acts.size());
  const auto& confusion = e.confusion;
  std::cout << tableHeader(acts) << tableRow(approachName(model.representation), e, acts);
  std::cout << "\n"
            << e.counted << " test instances (" << e.unmatched
            << " never matched to a track, counted wrong";
  if (e.unknown) std::cout << "; " << e.unknown << " of activities the model does not know";
  std::cout << "), " << e.frames << " frames on " << e.workers << " worker(s), "
            << std::setprecision(2) << e.pipelineMsPerFrame
            << " ms per frame for localization + tracking + features, " << e.classifyMs
            << " ms to encode and classify every instance\n";
  if (!jsonOut.empty()) {
    nlohmann::json conf = nlohmann::json::array();
    for (const auto& row : confusion) conf.push_back(row);
    const nlohmann::json doc{{"format", "adhuc-eval/1"},
                             {"source", source},
                             {"engine", recognition::engineFingerprint()},
                             {"model", modelFile},
                             {"representation", features::representationName(model.representation)},
                             {"localizer", localization::localizerKindName(e.localizer)},
                             {"workers", e.workers},
                             {"overall", e.overall},
                             {"per_activity", perActivityJson(e, acts)},
                             {"instances", e.counted},
                             {"unmatched", e.unmatched},
                             {"fps", e.fps},
                             {"frames", e.frames},
                             {"activities", acts},
                             {"confusion", conf},
                             {"outcomes", outcomesJson(e)}};
    writeFileAtomically(jsonOut, doc.dump(1) + "\n");
  }
  if (!confusionOut.empty()) {
    // Rows: truth; columns: predicted, then "not found".
    const int cell = 60, margin = 90;
    cv::Mat img(margin + cell * n + 10, margin + cell * (n + 1) + 10, CV_8UC3,
                cv::Scalar(255, 255, 255));
    for (int r = 0; r < n; ++r) {
      int rowTotal = 0;
      for (int k = 0; k <= n; ++k) rowTotal += confusion[std::size_t(r)][std::size_t(k)];
      for (int k = 0; k <= n; ++k) {
        const double share =
            rowTotal ? double(confusion[std::size_t(r)][std::size_t(k)]) / rowTotal : 0.0;
        const int g = int(255 - 200 * share);
        const cv::Rect box(margin + k * cell, margin + r * cell, cell, cell);
        cv::rectangle(img, box, cv::Scalar(255, g, g), cv::FILLED);
        cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
        cv::putText(img, std::to_string(confusion[std::size_t(r)][std::size_t(k)]),
                    cv::Point(box.x + 14, box.y + 36), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                    cv::Scalar(0, 0, 0), 1);
      }
      cv::putText(img, acts[std::size_t(r)], cv::Point(6, margin + r * cell + 36),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
    }
    for (int k = 0; k <= n; ++k)
      cv::putText(img, k < n ? acts[std::size_t(k)] : std::string("none"),
                  cv::Point(margin + k * cell + 4, margin - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0), 1);
    cv::putText(img, "truth \\ predicted", cv::Point(6, 24), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1);
    writePicture(confusionOut, img);
  }
  return 0;
}

int cmdCompare(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;
  std::string source, jsonOut, chartOut, list;
  TrainOptions t;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "compare") || trainOption(args, i, t, "compare")) continue;
    const std::string& a = args[i];
    if ((a == "--json" || a == "--chart" || a == "--representations") && i + 1 < args.size())
      (a == "--json" ? jsonOut : a == "--chart" ? chartOut : list) = args[++i];
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("compare: unknown option '" + a + "'");
  }
  if (source.empty()) usageError("compare: needs a source");
  if (o.split) usageError("compare: trains on the training split and tests on the test split");
  if (t.delta) usageError("compare: --delta would change every AdHuC row; use train and eval");
  if (t.sigma0) usageError("compare: --sigma0 would change every AdHuC row; use train and eval");
  if (t.cuboidSideSigmas) usageError("compare: --cuboid-side: use train and eval");
  if (t.harrisSideSigmas) usageError("compare: --harris-side: use train and eval");
  std::vector<features::Representation> reps;
  if (list.empty())
    reps = features::allRepresentations();
  else
    for (const std::string& name : splitList(list))
      reps.push_back(features::representationNamed(name));
  const auto train = limit(openSequences(source, armi::Split::Train), o);
  const auto test = limit(openSequences(source, armi::Split::Test), o);
  if (train.empty() || test.empty())
    usageError("compare: '" + source + "' needs sequences in both its training and test splits");
  for (const auto& a : train)
    for (const auto& b : test)
      if (a.name == b.name)
        usageError("compare: '" + source + "' has no training/test split (" + a.name +
                   " is in both)");
  bool hasColor = false;
  if (auto first = train.front().open())
    if (auto f = first->next()) hasColor = f->hasColor();

  struct Row {
    features::Representation representation;
    recognition::ActivityModel model;
    Evaluation evaluation;
    double trainMinutes = 0;
  };
  std::vector<Row> rows;
  std::vector<std::pair<std::string, std::string>> skipped;
  for (const auto r : reps) {
    if (features::representationNeedsColor(r) && !hasColor) {
      skipped.emplace_back(features::representationName(r),
                           "needs color; the source is depth-only");
      continue;
    }
    std::cerr << "compare: " << features::representationName(r) << "\n";
    Row row{r, {}, {}, 0.0};
    t.representation = r;
    TrainOptions rowOptions = t;  // each row's cache: a folder of its own, named after it
    if (t.featureCache) rowOptions.featureCache = *t.featureCache / features::representationName(r);
    // One representation that cannot be trained here (e.g. no feature at
    // all, so no codebook) is reported and skipped; the others still run.
    try {
      row.model = trainModel(device, train, o, rowOptions, source, row.trainMinutes);
      row.evaluation = evaluate(device, test, o, row.model, t.workers, rowOptions.featureCache);
    } catch (const Error& e) {
      std::cerr << "compare: " << features::representationName(r) << ": skipped: " << e.what()
                << "\n";
      skipped.emplace_back(features::representationName(r), e.what());
      continue;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    for (const auto& [name, why] : skipped) std::cerr << name << ": " << why << "\n";
    std::cerr << "compare: no representation could be trained and tested\n";
    return 1;
  }
  std::set<std::string> names;
  for (const auto& row : rows)
    names.insert(row.model.activities.begin(), row.model.activities.end());
  const std::vector<std::string> columns(names.begin(), names.end());
  std::cout << tableHeader(columns);
  for (const auto& row : rows)
    std::cout << tableRow(approachName(row.representation), row.evaluation, columns);
  std::cout << "\n"
            << train.size() << " training and " << test.size()
            << " test sequences; every representation trained and tested in this run with "
            << t.codebook.words << " words and the same SVM protocol, by the engine build "
            << recognition::engineFingerprint()
            << (t.featureCache ? " (its feature caches refuse features of any other)" : "")
            << "\n";
  for (const auto kind :
       {localization::LocalizerKind::AdHuC, localization::LocalizerKind::Baseline}) {
    std::string who;
    for (const auto& row : rows)
      if (row.evaluation.localizer == kind)
        who += (who.empty() ? "" : ", ") + features::representationName(row.representation);
    if (!who.empty()) std::cout << localizerLine(kind) << ": " << who << "\n";
  }
  // Every other row paired with AdHuC's, instance by instance: whether a
  // difference is more than the test set's noise.
  const auto ours = std::find_if(rows.begin(), rows.end(), [](const Row& r) {
    return r.representation == features::Representation::AdHuC;
  });
  std::vector<std::optional<evaluation::PairedComparison>> paired(rows.size());
  if (ours != rows.end()) {
    const auto adhuc = scored(ours->evaluation);
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (&rows[k] != &*ours)
        paired[k] = evaluation::comparePaired(adhuc, scored(rows[k].evaluation));
  }
  if (std::any_of(paired.begin(), paired.end(), [](const auto& p) { return p.has_value(); })) {
    std::cout << "\npaired with AdHuC on the same test instances (McNemar's exact test, "
                 "two-sided; instances only one of the two got right):\n";
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (const auto& p = paired[k])
        std::cout << "  " << features::representationName(rows[k].representation) << ": "
                  << p->onlyFirst << " only AdHuC right, " << p->onlySecond << " only it right, of "
                  << p->paired << "; p = " << std::setprecision(3) << p->p << "\n";
  }
  for (const auto& [name, why] : skipped) std::cout << name << ": skipped (" << why << ")\n";
  if (!jsonOut.empty()) {
    nlohmann::json list = nlohmann::json::array(), skip = nlohmann::json::array();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& row = rows[k];
      nlohmann::json r{{"name", features::representationName(row.representation)},
                       {"localizer", localization::localizerKindName(row.evaluation.localizer)},
                       {"overall", row.evaluation.overall},
                       {"per_activity", perActivityJson(row.evaluation, columns)},
                       {"fps", row.evaluation.fps},
                       {"instances", row.evaluation.counted},
                       {"unmatched", row.evaluation.unmatched},
                       {"train_minutes", row.trainMinutes},
                       {"cross_validation_accuracy", row.model.crossValidationAccuracy},
                       {"outcomes", outcomesJson(row.evaluation)}};
      if (const auto& p = paired[k])
        r["paired_with_adhuc"] = {{"paired", p->paired},
                                  {"only_adhuc_right", p->onlyFirst},
                                  {"only_this_right", p->onlySecond},
                                  {"mcnemar_exact_p", p->p}};
      list.push_back(std::move(r));
    }
    for (const auto& [name, why] : skipped) skip.push_back({{"name", name}, {"why", why}});
    const nlohmann::json doc{{"format", "adhuc-compare/1"},
                             {"source", source},
                             {"engine", recognition::engineFingerprint()},
                             {"training_sequences", train.size()},
                             {"test_sequences", test.size()},
                             {"words", t.codebook.words},
                             {"activities", columns},
                             {"representations", list},
                             {"skipped", skip}};
    writeFileAtomically(jsonOut, doc.dump(1) + "\n");
  }
  if (!chartOut.empty()) {
    // Overall accuracy per representation, one bar each, the frame rate beside it.
    const int barH = 34, left = 260, width = 420, top = 40;
    cv::Mat img(top + barH * int(std::max<std::size_t>(rows.size(), 1)) + 30, left + width + 170,
                CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(img, "overall accuracy (%) and frame rate, " + source, cv::Point(8, 24),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& e = rows[k].evaluation;
      const int y = top + int(k) * barH;
      const bool ours = rows[k].representation == features::Representation::AdHuC;
      cv::rectangle(img, cv::Rect(left, y + 4, std::max(1, int(width * e.overall)), barH - 10),
                    ours ? cv::Scalar(60, 120, 220) : cv::Scalar(170, 170, 170), cv::FILLED);
      cv::putText(img, features::representationName(rows[k].representation),
                  cv::Point(8, y + barH / 2 + 5), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(0, 0, 0), 1);
      std::ostringstream label;
      label << std::fixed << std::setprecision(1) << 100.0 * e.overall << "%  "
            << std::setprecision(1) << e.fps << " Hz";
      cv::putText(img, label.str(), cv::Point(left + width + 8, y + barH / 2 + 5),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
    }
    writePicture(chartOut, img);
  }
  return 0;
}

namespace {

// A string field of `j`, or "" where there is none.
std::string text(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// One row's outcomes from an `eval --json` file (its one row) or a
// `compare --json` file (the row named `row`, or its only one). DataError
// naming the file and field for anything else.
std::vector<evaluation::ScoredInstance> outcomesFromFile(const std::string& file,
                                                         const std::string& row,
                                                         std::string& name) {
  std::ifstream in(file);
  if (!in) throw DataError(file + ": cannot be read");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw DataError(file + ": not JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) throw DataError(file + ": expected an eval or compare JSON object");
  nlohmann::json rep;
  std::string field;
  if (doc.contains("representations")) {
    const auto& list = doc["representations"];
    if (!list.is_array()) throw DataError(file + ": representations: expected a list");
    std::string names;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& r = list[k];
      const std::string n = text(r, "name");
      names += (names.empty() ? "" : ", ") + n;
      if ((row.empty() && list.size() == 1) || (!row.empty() && n == row)) {
        rep = r;
        field = "representations[" + std::to_string(k) + "]";
      }
    }
    if (rep.is_null())
      throw DataError(file + ": representations: " +
                      (row.empty() ? "more than one row (" + names + "); name one with --rows"
                                   : "no row '" + row + "' (" + names + ")"));
  } else {
    if (!row.empty() && text(doc, "representation") != row)
      throw DataError(file + ": representation: '" + text(doc, "representation") + "', not '" +
                      row + "'");
    rep = doc;
    field = "";
  }
  const std::string at = file + ": " + (field.empty() ? "" : field + ".");
  name = !text(rep, "name").empty() ? text(rep, "name") : text(doc, "representation");
  if (name.empty()) name = "?";
  if (!rep.contains("outcomes"))
    throw DataError(at + "outcomes: missing (files written before 2026-12-17 have none)");
  const auto& list = rep["outcomes"];
  if (!list.is_array()) throw DataError(at + "outcomes: expected a list");
  std::vector<evaluation::ScoredInstance> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& o = list[i];
    const std::string where = at + "outcomes[" + std::to_string(i) + "]";
    try {
      Outcome x;
      x.sequence = o.at("sequence").get<std::string>();
      x.person = o.at("person").get<int>();
      x.start = o.at("start").get<std::int64_t>();
      x.end = o.at("end").get<std::int64_t>();
      x.correct = o.at("correct").get<bool>();
      out.push_back({x.key(), x.correct});
    } catch (const nlohmann::json::exception& e) {
      throw DataError(where + ": " + e.what());
    }
  }
  return out;
}

}  // namespace

int cmdPaired(const std::vector<std::string>& args) {
  std::vector<std::string> files, rows;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--rows" && i + 1 < args.size())
      rows = splitList(args[++i]);
    else if (!args[i].starts_with("-"))
      files.push_back(args[i]);
    else
      usageError("paired: unknown option '" + args[i] + "'");
  }
  if (files.size() != 2) usageError("paired: needs two JSON files (eval or compare --json)");
  if (rows.empty()) rows = {"", ""};
  if (rows.size() != 2) usageError("paired: --rows needs two names, A,B");
  std::string nameA, nameB;
  const auto a = outcomesFromFile(files[0], rows[0], nameA);
  const auto b = outcomesFromFile(files[1], rows[1], nameB);
  const auto p = evaluation::comparePaired(a, b);
  if (p.paired == 0)
    throw DataError(files[0] + " and " + files[1] + ": no test instance in common");
  std::cout << nameA << " (" << files[0] << ") against " << nameB << " (" << files[1]
            << "), paired on " << p.paired << " test instances (" << a.size() - p.paired << " and "
            << b.size() - p.paired << " in one file only, left out):\n  " << p.onlyFirst << " only "
            << nameA << " right, " << p.onlySecond << " only " << nameB
            << " right; McNemar's exact test, two-sided: p = " << std::setprecision(3) << p.p
            << "\n";
  return 0;
}

}  // namespace adhuc::cli
