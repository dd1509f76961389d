// adhuc run and adhuc demo: streaming recognition. Each person's current
// activity is the model's answer for the bag of words of that person's
// features over a sliding window of recent frames (docs/recognition.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

#ifndef ADHUC_DEFAULT_ACTIVITY_MODEL
#define ADHUC_DEFAULT_ACTIVITY_MODEL ""
#endif
#ifndef ADHUC_INSTALLED_MODELS
#define ADHUC_INSTALLED_MODELS "share/adhuc/models"
#endif

namespace adhuc::cli {

namespace fs = std::filesystem;

namespace {

// The shipped model: $ADHUC_ACTIVITY_MODEL, else beside an installed program
// (BIN/../share/adhuc/models), else in the source tree this was built from.
std::string defaultActivityModel() {
  if (const char* env = std::getenv("ADHUC_ACTIVITY_MODEL"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> tried;
  if (!ec)
    tried.push_back(exe.parent_path().parent_path() / ADHUC_INSTALLED_MODELS / "activity_sim.json");
  tried.emplace_back(ADHUC_DEFAULT_ACTIVITY_MODEL);
  for (const auto& p : tried)
    if (!p.empty() && fs::is_regular_file(p, ec)) return p.string();
  std::string where;
  for (const auto& p : tried) where += (where.empty() ? "" : ", ") + p.string();
  usageError("no default activity model (looked in " + where +
             "; set ADHUC_ACTIVITY_MODEL or pass --model MODEL)");
}

struct RunOptions {
  std::string source, model, draw, video, jsonOut;
  int window = 90;  // frames of features per decision: 3 s at 30 Hz
  PipelineOptions pipeline;
};

struct PersonState {
  std::deque<std::pair<std::int64_t, int>> words;  // (frame, word) in the window
  std::string activity;
  std::vector<double> scores;
};

// Streams one source: prints a JSON line per frame, draws if asked.
int runStream(const RunOptions& o, const DeviceSelection& device) {
  const auto model = recognition::ActivityModel::load(o.model);
  auto sequences = limit(openSequences(o.source, o.pipeline.split), o.pipeline);
  if (sequences.empty()) usageError("run: '" + o.source + "' holds no sequence");
  auto backend = makeBackend(device);
  std::cerr << "run: " << backend->description() << "; model " << model.name << "\n";
  if (!o.draw.empty()) fs::create_directories(o.draw);
  cv::VideoWriter video;
  std::ostringstream lines;
  std::int64_t frames = 0;
  double ms = 0;
  const Localizer::Parameters lp = localizerParameters(o.pipeline);
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    features::PersonFeatures extractor(model.representation, model.features);
    std::map<int, PersonState> people;
    runSequence(
        sequences[s], o.pipeline, lp, [](const RgbdFrame&, const FrameSource&) {},
        [&](const FrameRun& r, const FrameSource&) {
          const auto t0 = std::chrono::steady_clock::now();
          const auto feats = extractor.process(*backend, r.frame, r.regions);
          recognition::DescriptorMatrix d(description::kDescriptorLength);
          for (const auto& f : feats) d.add(f.descriptor);
          const auto words = recognition::assignWords(*backend, d, model.codebook);
          for (std::size_t i = 0; i < feats.size(); ++i)
            people[feats[i].person].words.emplace_back(feats[i].frame, words[i]);
          // Decide for everyone in view from their window.
          std::vector<std::vector<float>> histograms;
          std::vector<int> ids;
          for (const auto& reg : r.regions) {
            auto& p = people[reg.id];
            while (!p.words.empty() && p.words.front().first <= r.frame.index - o.window)
              p.words.pop_front();
            if (p.words.empty()) continue;
            std::vector<int> w;
            for (const auto& [t, word] : p.words) w.push_back(word);
            histograms.push_back(recognition::wordHistogram(w, model.codebook.words.rows()));
            ids.push_back(reg.id);
          }
          if (!histograms.empty()) {
            const auto dec = model.decisions(
                *backend, recognition::histogramRows(histograms, model.codebook.words.rows()));
            for (std::size_t k = 0; k < ids.size(); ++k) {
              auto& p = people[ids[k]];
              p.scores.assign(std::size_t(dec.width()), 0.0);
              int best = 0;
              for (int a = 0; a < dec.width(); ++a) {
                p.scores[std::size_t(a)] = dec.at(a, int(k));
                if (dec.at(a, int(k)) > dec.at(best, int(k))) best = a;
              }
              p.activity = model.activities[std::size_t(best)];
            }
          }
          ms += r.localizeMs + r.trackMs + msSince(t0);
          ++frames;
          nlohmann::json line{{"sequence", sequences[s].name},
                              {"frame", r.frame.index},
                              {"people", nlohmann::json::array()}};
          for (const auto& reg : r.regions) {
            const auto& p = people[reg.id];
            nlohmann::json j{
                {"id", reg.id},
                {"box", {reg.box.x, reg.box.y, reg.box.width, reg.box.height}},
                {"center", {reg.centroid[0], reg.centroid[1], reg.centroid[2]}},
                {"activity", p.activity.empty() ? nullptr : nlohmann::json(p.activity)}};
            if (!p.scores.empty()) {
              nlohmann::json sc = nlohmann::json::object();
              for (std::size_t a = 0; a < p.scores.size(); ++a)
                sc[model.activities[a]] = p.scores[a];
              j["scores"] = sc;
            }
            line["people"].push_back(j);
          }
          (o.jsonOut.empty() ? std::cout : lines) << line.dump() << "\n";
          if (o.draw.empty() && o.video.empty()) return;
          cv::Mat img = frameImage(r.frame);
          for (const auto& f : feats)  // features are of an earlier frame: drawn where they were
            cv::circle(img, cv::Point(f.x, f.y), std::max(2, f.region.side / 2), idColor(f.person),
                       1, cv::LINE_AA);
          for (const auto& reg : r.regions) {
            const cv::Scalar c = idColor(reg.id);
            cv::rectangle(img, cv::Rect(reg.box.x, reg.box.y, reg.box.width, reg.box.height), c, 2);
            const auto& p = people[reg.id];
            const std::string label = "#" + std::to_string(reg.id) + " " +
                                      (p.activity.empty() ? std::string("...") : p.activity);
            cv::putText(img, label, cv::Point(reg.box.x + 2, std::max(14, reg.box.y - 5)),
                        cv::FONT_HERSHEY_SIMPLEX, 0.6, c, 2);
          }
          cv::putText(img, "frame " + std::to_string(r.frame.index), cv::Point(6, img.rows - 8),
                      cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1);
          if (!o.draw.empty()) {
            char name[64];
            std::snprintf(name, sizeof name, "s%03zu_%06lld.png", s,
                          static_cast<long long>(r.frame.index));
            const auto file = fs::path(o.draw) / name;
            if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write");
          }
          if (!o.video.empty()) {
            if (!video.isOpened()) {
              const auto tmp = fs::path(o.video).parent_path() /
                               ("." + fs::path(o.video).filename().string() + ".partial.avi");
              video.open(tmp.string(), cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         r.frame.camera.fps > 0 ? r.frame.camera.fps : 30.0, img.size());
              if (!video.isOpened()) throw Error(o.video + ": cannot write the video");
            }
            video.write(img);
          }
        });
  }
  if (video.isOpened()) {
    video.release();
    const auto tmp = fs::path(o.video).parent_path() /
                     ("." + fs::path(o.video).filename().string() + ".partial.avi");
    fs::rename(tmp, o.video);  // the finished video appears at once
  }
  if (!o.jsonOut.empty()) writeFileAtomically(o.jsonOut, lines.str());
  std::cerr << "run: " << frames << " frames, " << std::fixed << std::setprecision(2)
            << (frames ? ms / double(frames) : 0.0) << " ms per frame ("
            << (ms > 0 ? 1000.0 * double(frames) / ms : 0.0) << " frames/s), the whole pipeline\n";
  return 0;
}

}  // namespace

int cmdRun(const std::vector<std::string>& args, const DeviceSelection& device) {
  RunOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o.pipeline, "run")) continue;
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) usageError("run: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--model")
      o.model = value();
    else if (a == "--draw")
      o.draw = value();
    else if (a == "--video")
      o.video = value();
    else if (a == "--json")
      o.jsonOut = value();
    else if (a == "--window")
      o.window = int(std::clamp<std::uint64_t>(parseNumber(a, value()), 1, 100000));
    else if (!a.starts_with("-") && o.source.empty())
      o.source = a;
    else
      usageError("run: unknown option '" + a + "'");
  }
  if (o.source.empty()) usageError("run: needs a source");
  if (o.model.empty()) o.model = defaultActivityModel();
  return runStream(o, device);
}

int cmdDemo(const std::vector<std::string>& args, const DeviceSelection& device) {
  RunOptions o;
  o.source = "sim:paper:2026";
  o.video = "adhuc_demo.avi";
  o.jsonOut = "adhuc_demo.jsonl";
  o.pipeline.maxFrames = 600;  // 20 s
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if ((a == "--model" || a == "--video" || a == "--source" || a == "--json") &&
        i + 1 < args.size())
      (a == "--model"   ? o.model
       : a == "--video" ? o.video
       : a == "--json"  ? o.jsonOut
                        : o.source) = args[++i];
    else if (a == "--frames" && i + 1 < args.size())
      o.pipeline.maxFrames = std::int64_t(parseNumber(a, args[++i]));
    else
      usageError("demo: unknown option '" + a + "'");
  }
  if (o.model.empty()) o.model = defaultActivityModel();
  if (!fs::exists(o.model))
    throw Error("demo: the model '" + o.model +
                "' is missing (models/README.md says how to train the shipped one)");
  std::cerr << "demo: a simulated Simon Says scene (" << o.source << ", " << o.pipeline.maxFrames
            << " frames) with the shipped model " << o.model << "\n";
  const int rc = runStream(o, device);
  std::cerr << "demo: wrote " << o.video << " (annotated video) and " << o.jsonOut
            << " (each person's activity per frame, JSON lines)\n";
  return rc;
}

}  // namespace adhuc::cli
