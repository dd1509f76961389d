// adhuc train and adhuc eval: recognition end to end (METHOD.md sec. 5,
// docs/recognition.md). Both run the engine's own localization, tracking and
// features; instances take the features of the track matched to them.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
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

#include "adhuc/adhuc.hpp"
#include "adhuc/recognition/activity_model.hpp"
#include "adhuc/recognition/instances.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

namespace adhuc::cli {

namespace fs = std::filesystem;
using recognition::Instance;

namespace {

// A progress bar on stderr, redrawn at most ~10 times a second.
class ProgressBar {
 public:
  explicit ProgressBar(std::string what) : what_(std::move(what)) {}
  void show(std::int64_t done, std::int64_t total, const std::string& note = {}) {
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const int width = 30;
    const int filled = total > 0 ? int(width * std::min(done, total) / total) : 0;
    std::cerr << "\r" << what_ << " [" << std::string(std::size_t(filled), '#')
              << std::string(std::size_t(width - filled), ' ') << "] " << done;
    if (total > 0) std::cerr << "/" << total;
    if (!note.empty()) std::cerr << " " << note;
    std::cerr << "   " << std::flush;
    if (total > 0 && done >= total) std::cerr << "\n";
  }

 private:
  std::string what_;
  std::chrono::steady_clock::time_point last_{};
};

struct Collected {
  std::vector<Instance> instances;
  recognition::CollectionStats stats;
  int workers = 1;
};

// Every instance of every sequence, with a progress bar over frames. The
// sequences are shared among as many workers as the machine has cores, each
// with its own backend (a Backend serves one thread); results keep the
// sequences' order, so they do not depend on the number of workers.
Collected collect(const DeviceSelection& device, const std::vector<SequenceOpener>& sequences,
                  const PipelineOptions& o, features::Representation representation,
                  const features::HumanCenteredFeatures::Parameters& fp, unsigned maxWorkers) {
  std::int64_t total = 0;
  for (const auto& s : sequences)
    total += s.frames ? (o.maxFrames >= 0 ? std::min(*s.frames, o.maxFrames) : *s.frames) : 0;
  const Localizer::Parameters lp = localizerParameters(o);
  std::vector<std::vector<Instance>> parts(sequences.size());
  std::vector<recognition::CollectionStats> stats(sequences.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::int64_t> frames{0};
  std::mutex printing;
  std::exception_ptr failure;
  ProgressBar bar("features");
  auto work = [&] {
    try {
      auto backend = makeBackend(device);
      for (std::size_t s; (s = next++) < sequences.size();) {
        auto src = sequences[s].open();
        parts[s] = recognition::collectInstances(
            *backend, *src, sequences[s].name, sequences[s].split, lp,
            trackerParameters(o, sequences[s]), representation, fp, o.maxFrames, stats[s], [&] {
              const auto n = ++frames;
              std::lock_guard lock(printing);
              bar.show(n, total, sequences[s].name);
            });
      }
    } catch (...) {
      std::lock_guard lock(printing);
      if (!failure) failure = std::current_exception();
      next = sequences.size();
    }
  };
  const unsigned workers =
      std::max(1u, std::min<unsigned>(maxWorkers ? maxWorkers : std::thread::hardware_concurrency(),
                                      unsigned(sequences.size())));
  std::vector<std::thread> threads;
  for (unsigned w = 0; w < workers; ++w) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  Collected c;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    for (auto& in : parts[s]) c.instances.push_back(std::move(in));
    c.stats.frames += stats[s].frames;
    c.stats.pipelineMs += stats[s].pipelineMs;
    c.stats.features += stats[s].features;
  }
  bar.show(c.stats.frames, c.stats.frames);
  c.workers = int(workers);
  return c;
}

std::vector<float> histogramOf(Backend& backend, const Instance& in,
                               const recognition::Codebook& codebook) {
  return recognition::wordHistogram(recognition::assignWords(backend, in.descriptors, codebook),
                                    codebook.words.rows());
}

}  // namespace

int cmdTrain(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;
  o.split = armi::Split::Train;
  std::string source, out, name;
  recognition::CodebookParameters cp;
  recognition::SvmParameters sp;
  unsigned workers = 0;  // 0: one per core
  auto representation = features::Representation::AdHuC;
  std::optional<double> delta;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "train")) continue;
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) usageError("train: " + a + " needs a value");
      return args[++i];
    };
    if (a == "-o" || a == "--out")
      out = value();
    else if (a == "--name")
      name = value();
    else if (a == "--representation")
      representation = features::representationNamed(value());
    else if (a == "--delta")  // the pass-through half-width, metres (paper: 0.25)
      delta = parseReal("train: " + a, value());
    else if (a == "--workers")
      workers = unsigned(std::clamp<std::uint64_t>(parseNumber(a, value()), 1, 64));
    else if (a == "--words")
      cp.words = int(std::clamp<std::uint64_t>(parseNumber(a, value()), 2, 100000));
    else if (a == "--samples")
      cp.samples = int(std::clamp<std::uint64_t>(parseNumber(a, value()), 1, 100000000));
    else if (a == "--iterations")
      cp.maxIterations = int(std::min<std::uint64_t>(parseNumber(a, value()), 1000));
    else if (a == "--seed")
      cp.seed = sp.seed = parseNumber(a, value());
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("train: unknown option '" + a + "'");
  }
  if (source.empty() || out.empty()) usageError("train: needs a source and -o MODEL");
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("train: '" + source + "' holds no sequence");
  auto backend = makeBackend(device);
  std::cerr << "train: " << features::representationName(representation) << " features, "
            << backend->description() << "\n";
  const auto started = std::chrono::steady_clock::now();

  recognition::ActivityModel model;
  model.name = name.empty() ? "trained on " + source : name;
  model.codebookParameters = cp;
  model.representation = representation;
  if (delta) {
    if (!(*delta > 0.0) || *delta > 8.0) usageError("train: --delta must be in (0, 8] metres");
    model.features.detection.deltaM = *delta;
  }
  Collected c = collect(device, sequences, o, model.representation, model.features, workers);
  std::set<std::string> activities;
  recognition::DescriptorMatrix all(description::kDescriptorLength);
  std::size_t used = 0, unmatched = 0, empty = 0;
  for (const auto& in : c.instances) {
    if (in.track < 0) {
      ++unmatched;
      continue;
    }
    if (in.descriptors.rows() == 0) {
      ++empty;
      continue;
    }
    activities.insert(in.activity);
    ++used;
    for (int r = 0; r < in.descriptors.rows(); ++r) all.addQuantized(in.descriptors.row(r));
  }
  std::cerr << "train: " << c.instances.size() << " instances, " << used << " with features ("
            << unmatched << " never matched to a track, " << empty << " matched without features), "
            << all.rows() << " descriptors\n";
  if (activities.size() < 2) throw DataError(source + ": fewer than two activities with features");
  model.activities.assign(activities.begin(), activities.end());

  ProgressBar seeding("codebook: k-means++ seeding"), lloyd("codebook: k-means iterations");
  model.codebook = recognition::trainCodebook(
      *backend, all, cp, [&](const std::string& stage, int done, int total) {
        (stage == "seeding" ? seeding : lloyd).show(done, total);
      });
  std::cerr << "\ncodebook: " << model.codebook.words.rows() << " words after "
            << model.codebook.iterations << " iterations (" << model.codebook.changed
            << " assignments changed in the last)\n";

  std::vector<std::vector<float>> histograms;
  std::vector<int> labels;
  for (const auto& in : c.instances) {
    if (in.track < 0 || in.descriptors.rows() == 0) continue;
    histograms.push_back(histogramOf(*backend, in, model.codebook));
    labels.push_back(int(std::find(model.activities.begin(), model.activities.end(), in.activity) -
                         model.activities.begin()));
  }
  recognition::trainSvms(*backend, model,
                         recognition::histogramRows(histograms, model.codebook.words.rows()),
                         labels, sp, [](const std::string& line) { std::cerr << line << "\n"; });
  model.save(out);
  const double minutes =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() / 60.0;
  std::cerr << "train: wrote " << out << ": " << model.activities.size() << " activities, gamma "
            << model.gamma << ", C " << model.c << ", cross-validation accuracy "
            << model.crossValidationAccuracy << "; " << std::fixed << std::setprecision(1)
            << minutes << " min\n";
  return 0;
}

int cmdEval(const std::vector<std::string>& args, const DeviceSelection& device) {
  PipelineOptions o;
  o.split = armi::Split::Test;
  std::string source, modelFile, jsonOut, confusionOut;
  unsigned workers = 0;  // 0: one per core
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "eval")) continue;
    const std::string& a = args[i];
    if (a == "--workers" && i + 1 < args.size())
      workers = unsigned(std::clamp<std::uint64_t>(parseNumber(a, args[++i]), 1, 64));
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
  auto backend = makeBackend(device);
  std::cerr << "eval: " << backend->description() << "\n";
  Collected c = collect(device, sequences, o, model.representation, model.features, workers);

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> histograms;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < c.instances.size(); ++i)
    if (c.instances[i].track >= 0) {
      histograms.push_back(histogramOf(*backend, c.instances[i], model.codebook));
      which.push_back(i);
    }
  std::vector<int> predicted(c.instances.size(), -1);
  if (!histograms.empty()) {
    const auto p = model.predict(
        *backend, recognition::histogramRows(histograms, model.codebook.words.rows()));
    for (std::size_t k = 0; k < which.size(); ++k) predicted[which[k]] = p[k];
  }
  const double classifyMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const auto& acts = model.activities;
  const int n = int(acts.size());
  std::vector<std::vector<int>> confusion(std::size_t(n), std::vector<int>(std::size_t(n) + 1, 0));
  std::map<std::string, std::pair<int, int>> perActivity;  // correct, total
  int correct = 0, counted = 0, unknown = 0;
  for (std::size_t i = 0; i < c.instances.size(); ++i) {
    const auto& in = c.instances[i];
    const auto it = std::find(acts.begin(), acts.end(), in.activity);
    if (it == acts.end()) {
      ++unknown;  // an activity the model never learnt: still counted, always wrong
    }
    const int truth = int(it - acts.begin());
    const bool ok = it != acts.end() && predicted[i] == truth;
    auto& pa = perActivity[in.activity];
    pa.first += ok;
    pa.second += 1;
    correct += ok;
    ++counted;
    if (it != acts.end())
      confusion[std::size_t(truth)]
               [predicted[i] < 0 ? std::size_t(n) : std::size_t(predicted[i])] += 1;
  }
  const double overall = counted ? double(correct) / double(counted) : 0.0;
  const double totalMs = c.stats.pipelineMs + classifyMs;
  const double fps = totalMs > 0 ? double(c.stats.frames) / (totalMs / 1000.0) : 0.0;

  std::ostringstream md;
  md << std::fixed << std::setprecision(1);
  md << "| approach |";
  for (const auto& a : acts) md << " " << a << " |";
  md << " overall | frame rate |\n|---|";
  for (std::size_t k = 0; k < acts.size(); ++k) md << "---|";
  md << "---|---|\n| "
     << (model.representation == features::Representation::AdHuC
             ? std::string("AdHuC (this engine)")
             : features::representationName(model.representation))
     << " |";
  nlohmann::json per = nlohmann::json::object();
  for (const auto& a : acts) {
    const auto& pa = perActivity[a];
    if (pa.second == 0) {  // no test instance of it
      per[a] = nullptr;
      md << " - |";
      continue;
    }
    const double v = double(pa.first) / double(pa.second);
    per[a] = v;
    md << " " << 100.0 * v << " |";
  }
  md << " " << 100.0 * overall << " | " << std::setprecision(2) << fps << " Hz |\n";
  std::cout << md.str();
  int unmatched = 0;
  for (const auto& in : c.instances) unmatched += in.track < 0;
  std::cout << "\n"
            << counted << " test instances (" << unmatched
            << " never matched to a track, counted wrong";
  if (unknown) std::cout << "; " << unknown << " of activities the model does not know";
  std::cout << "), " << c.stats.frames << " frames on " << c.workers << " worker(s), "
            << std::setprecision(2)
            << (c.stats.frames ? c.stats.pipelineMs / double(c.stats.frames) : 0.0)
            << " ms per frame for localization + tracking + features, " << classifyMs
            << " ms to encode and classify every instance\n";
  if (!jsonOut.empty()) {
    nlohmann::json conf = nlohmann::json::array();
    for (const auto& row : confusion) conf.push_back(row);
    const nlohmann::json doc{{"source", source},
                             {"model", modelFile},
                             {"representation", features::representationName(model.representation)},
                             {"workers", c.workers},
                             {"overall", overall},
                             {"per_activity", per},
                             {"instances", counted},
                             {"unmatched", unmatched},
                             {"fps", fps},
                             {"frames", c.stats.frames},
                             {"activities", acts},
                             {"confusion", conf}};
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
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", img, png)) throw Error(confusionOut + ": cannot encode the picture");
    writeFileAtomically(confusionOut, std::string(png.begin(), png.end()));
  }
  return 0;
}

}  // namespace adhuc::cli
