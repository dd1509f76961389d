// adhuc track, adhuc eval-tracking and adhuc train-rejector: the localization
// and tracking half of the engine (docs/localization.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"
#include "tools/adhuc/pipeline.hpp"

namespace adhuc::cli {

namespace fs = std::filesystem;
namespace {

nlohmann::json regionJson(const AffiliationRegion& r) {
  auto v3 = [](const localization::Vec3& v) {
    return nlohmann::json::array(
        {std::round(v[0] * 1e4) / 1e4, std::round(v[1] * 1e4) / 1e4, std::round(v[2] * 1e4) / 1e4});
  };
  return {{"id", r.id},
          {"box", {r.box.x, r.box.y, r.box.width, r.box.height}},
          {"center", v3(r.centroid)},
          {"cube_center", v3(r.center)},
          {"cube_size", v3(r.size)},
          {"height", std::round(r.heightM * 1e3) / 1e3}};
}

void drawFrame(const RgbdFrame& f, const std::vector<AffiliationRegion>& regions,
               const localization::LocalizationResult& loc, const fs::path& file) {
  cv::Mat img = frameImage(f);
  for (std::size_t i = 0; i < loc.rejected.size(); ++i) {
    const Rect& b = loc.rejected[i].box;
    if (loc.rejectedBy[i] == localization::Rejector::TooFewPoints) continue;
    cv::rectangle(img, cv::Rect(b.x, b.y, b.width, b.height), cv::Scalar(90, 90, 90), 1);
  }
  for (const auto& r : regions) {
    const cv::Scalar c = idColor(r.id);
    cv::rectangle(img, cv::Rect(r.box.x, r.box.y, r.box.width, r.box.height), c, 2);
    std::ostringstream label;
    label << "#" << r.id << " " << std::fixed << std::setprecision(1) << r.centroid[2] << "m";
    cv::putText(img, label.str(), cv::Point(r.box.x + 2, std::max(12, r.box.y - 4)),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 2);
  }
  cv::putText(img, "frame " + std::to_string(f.index), cv::Point(6, img.rows - 8),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1);
  if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write the picture");
}

// A CSV field (RFC 4180): quoted, inner quotes doubled, when it holds a
// comma, a quote or a line break (a dataset's sequence names may).
std::string csvField(const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The majority of what a candidate's pixels show in a simulated frame.
std::string whatItShows(const Image<std::int8_t>& objects,
                        const localization::LocalizationResult& loc,
                        const localization::Candidate& c) {
  std::map<int, int> votes;
  for (int i : c.points) {
    const int x = (i % loc.cloud.width) * loc.cloud.step,
              y = (i / loc.cloud.width) * loc.cloud.step;
    if (x < objects.width() && y < objects.height()) ++votes[std::max(-10, int(objects.at(x, y)))];
  }
  int best = sim::kRoom, n = -1;
  for (const auto& [label, count] : votes)
    if (count > n) best = label, n = count;
  return sim::objectLabelName(best);
}

}  // namespace

int cmdTrack(const std::vector<std::string>& args) {
  PipelineOptions o;
  std::string source, out, draw;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "track")) continue;
    const std::string& a = args[i];
    if ((a == "--out" || a == "-o" || a == "--draw") && i + 1 < args.size())
      (a == "--draw" ? draw : out) = args[++i];
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("track: unknown option '" + a + "'");
  }
  if (source.empty()) usageError("track: needs a source");
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("track: '" + source + "' holds no sequence");
  if (!draw.empty()) fs::create_directories(draw);
  const PipelineParameters pp = pipelineParameters(o, /*localization=*/true);
  auto backend = makeCpuReferenceBackend();  // localization and tracking only: host code
  nlohmann::json doc{
      {"format", "adhuc-tracks/1"}, {"source", source}, {"sequences", nlohmann::json::array()}};
  std::int64_t frames = 0;
  double ms = 0;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    nlohmann::json seq{{"name", sequences[s].name}, {"frames", nlohmann::json::array()}};
    const std::string described = runSequence(
        sequences[s], o, pp, *backend, [](const RgbdFrame&, const FrameSource&) {},
        [&](const FrameRun& r, const FrameSource&) {
          const auto& loc = r.result.localization;
          ms += r.result.ms.localizeMs + r.result.ms.trackMs;
          ++frames;
          if (r.n == 0 && !loc.hogSkipped.empty() && loc.hogSkipped != "disabled")
            std::cerr << "track: " << sequences[s].name << ": HOG rejector skipped ("
                      << loc.hogSkipped << ")\n";
          nlohmann::json people = nlohmann::json::array();
          for (const auto& a : r.result.regions) people.push_back(regionJson(a));
          seq["frames"].push_back({{"frame", r.frame.index}, {"people", people}});
          if (!draw.empty()) {
            char name[64];
            std::snprintf(name, sizeof name, "s%03zu_%06lld.png", s,
                          static_cast<long long>(r.frame.index));
            drawFrame(r.frame, r.result.regions, loc, fs::path(draw) / name);
          }
        });
    std::cerr << "track: " << sequences[s].name << ": " << described << "\n";
    doc["sequences"].push_back(std::move(seq));
  }
  const std::string text = doc.dump(1) + "\n";
  if (out.empty())
    std::cout << text;
  else
    writeFileAtomically(out, text);
  std::cerr << "track: " << frames << " frames, " << std::fixed << std::setprecision(2)
            << (frames ? ms / double(frames) : 0.0) << " ms per frame (localization + tracking)\n";
  return 0;
}

int cmdEvalTracking(const std::vector<std::string>& args) {
  PipelineOptions o;
  std::string source, jsonOut, falseOut, birthsOut;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, o, "eval-tracking")) continue;
    const std::string& a = args[i];
    if (a == "--json" && i + 1 < args.size())
      jsonOut = args[++i];
    else if (a == "--false-reports" && i + 1 < args.size())
      falseOut = args[++i];
    else if (a == "--births" && i + 1 < args.size())
      birthsOut = args[++i];
    else if (!a.starts_with("-") && source.empty())
      source = a;
    else
      usageError("eval-tracking: unknown option '" + a + "'");
  }
  if (source.empty()) usageError("eval-tracking: needs an ARMI dataset or a sim: source");
  const auto sequences = limit(openSequences(source, o.split), o);
  if (sequences.empty()) usageError("eval-tracking: '" + source + "' holds no sequence");
  const PipelineParameters pp = pipelineParameters(o, /*localization=*/true);
  auto backend = makeCpuReferenceBackend();  // localization and tracking only: host code
  evaluation::TrackingEvaluator eval;
  std::array<std::int64_t, localization::kRejectorCount> rejections{};
  std::array<double, 5> stageMs{};
  double trackMs = 0, totalMs = 0;
  std::vector<double> frameMs;
  std::int64_t frames = 0, hogSkipped = 0;
  std::string hogName;
  // Simulated sources know what each pixel shows: false reports by what they are.
  std::map<std::string, std::int64_t> falseBy;
  // --false-reports: one CSV line per report matched to nobody, to find them again.
  std::ostringstream falseCsv;
  falseCsv << "sequence,frame,id,shows,box_x,box_y,box_w,box_h,centroid_x_m,centroid_y_m,"
              "centroid_z_m,height_m\n";
  // --births: one CSV line per person's first report, with the HOG margins
  // it was confirmed on (Tracker::Parameters::birthHogMargin's evidence).
  std::ostringstream birthsCsv;
  birthsCsv << "sequence,frame,id,shows,false_report,hog_margins,mean_hog_margin\n";
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    eval.beginSequence();
    std::set<int> reported;
    auto needTruth = [&](const RgbdFrame& f, const FrameSource&) {
      if (!f.truth)
        throw DataError(sequences[s].name + ": frame " + std::to_string(f.index) +
                        ": no ground truth persons to evaluate against");
    };
    hogName = runSequence(
        sequences[s], o, pp, *backend, needTruth, [&](const FrameRun& fr, const FrameSource& src) {
          const FrameResult& r = fr.result;
          const auto& loc = r.localization;
          const double all = r.ms.localizeMs + r.ms.trackMs;
          trackMs += r.ms.trackMs;
          totalMs += all;
          frameMs.push_back(all);
          for (std::size_t k = 0; k < 5; ++k) stageMs[k] += loc.stageMs[k];
          for (std::size_t k = 0; k < rejections.size(); ++k) rejections[k] += loc.rejections[k];
          hogSkipped += !loc.hogSkipped.empty() && loc.hogSkipped != "disabled";
          const std::vector<bool> wrong = eval.addFrame(*fr.frame.truth, r.regions);
          const Image<std::int8_t>* objects = src.pixelObjectLabels();
          for (std::size_t k = 0; k < r.regions.size(); ++k) {
            const auto& reg = r.regions[k];
            // What its pixels show, counted once, only where it is written.
            std::optional<std::string> shown;
            auto shows = [&]() -> const std::string& {
              if (!shown)
                shown = objects ? whatItShows(*objects, loc, loc.people[std::size_t(reg.candidate)])
                                : std::string();
              return *shown;
            };
            if (!birthsOut.empty() && reported.insert(reg.id).second) {
              std::ostringstream margins;
              std::string mean;
              for (const auto& t : fr.pipeline.tracker().tracks()) {
                if (t.id != reg.id || t.birthMargins.empty()) continue;
                for (std::size_t m = 0; m < t.birthMargins.size(); ++m)
                  margins << (m ? ";" : "") << t.birthMargins[m];
                mean = std::to_string(t.meanBirthMargin());
              }
              birthsCsv << csvField(sequences[s].name) << ',' << fr.frame.index << ',' << reg.id
                        << ',' << shows() << ',' << int(wrong[k]) << ',' << margins.str() << ','
                        << mean << '\n';
            }
            if (!wrong[k]) continue;
            std::string what;
            if (objects) ++falseBy[what = shows()];
            if (!falseOut.empty())
              falseCsv << csvField(sequences[s].name) << ',' << fr.frame.index << ',' << reg.id
                       << ',' << what << ',' << reg.box.x << ',' << reg.box.y << ','
                       << reg.box.width << ',' << reg.box.height << ',' << reg.centroid[0] << ','
                       << reg.centroid[1] << ',' << reg.centroid[2] << ',' << reg.heightM << '\n';
          }
          ++frames;
        });
    const auto m = eval.result();
    std::cerr << "\reval-tracking: " << (s + 1) << "/" << sequences.size() << " sequences, "
              << frames << " frames, recall " << std::fixed << std::setprecision(3) << m.recall
              << ", precision " << m.precision << std::flush;
  }
  std::cerr << "\n";
  const auto m = eval.result();
  std::sort(frameMs.begin(), frameMs.end());
  const double median = frameMs.empty() ? 0 : frameMs[frameMs.size() / 2];
  const double perFrame = frames ? totalMs / double(frames) : 0;
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "## Tracking: " << source << "\n\n"
            << sequences.size() << " sequences, " << frames << " frames, localizer: " << hogName
            << (hogSkipped ? " (HOG skipped on " + std::to_string(hogSkipped) + " frames)" : "")
            << "\n\n| precision | recall | MOTA | IDF1 | ID switches | TP | FP | FN |\n"
            << "|---|---|---|---|---|---|---|---|\n"
            << "| " << m.precision << " | " << m.recall << " | " << m.mota << " | " << m.idf1
            << " | " << m.idSwitches << " | " << m.tp << " | " << m.fp << " | " << m.fn << " |\n\n"
            << "| rejector | candidates rejected |\n|---|---|\n";
  for (std::size_t k = 0; k < rejections.size(); ++k)
    std::cout << "| " << localization::rejectorName(localization::Rejector(k)) << " | "
              << rejections[k] << " |\n";
  if (!falseBy.empty() || m.fp == 0) {
    std::cout << "\n| false reports on (simulated scenes) | count |\n|---|---|\n";
    for (const char* k : {"person", "robot", "screen", "furniture", "room"})
      std::cout << "| " << k << (std::string(k) == "person" ? " (a part or a duplicate)" : "")
                << " | " << (falseBy.count(k) ? falseBy.at(k) : 0) << " |\n";
  }
  std::cout << "\n| stage | ms per frame |\n|---|---|\n" << std::setprecision(2);
  for (std::size_t k = 0; k < 5; ++k)
    std::cout << "| " << localization::kStageNames[k] << " | "
              << (frames ? stageMs[k] / double(frames) : 0.0) << " |\n";
  std::cout << "| tracking | " << (frames ? trackMs / double(frames) : 0.0) << " |\n"
            << "| all (mean) | " << perFrame << " |\n| all (median) | " << median << " |\n";
  if (!jsonOut.empty()) {
    nlohmann::json j{{"source", source},
                     {"sequences", sequences.size()},
                     {"frames", frames},
                     {"localizer", hogName},
                     {"precision", m.precision},
                     {"recall", m.recall},
                     {"mota", m.mota},
                     {"idf1", m.idf1},
                     {"id_switches", m.idSwitches},
                     {"tp", m.tp},
                     {"fp", m.fp},
                     {"fn", m.fn},
                     {"ms_per_frame", perFrame},
                     {"median_ms_per_frame", median}};
    for (std::size_t k = 0; k < rejections.size(); ++k)
      j["rejections"][localization::rejectorName(localization::Rejector(k))] = rejections[k];
    for (std::size_t k = 0; k < 5; ++k)
      j["stage_ms"][localization::kStageNames[k]] = frames ? stageMs[k] / double(frames) : 0.0;
    j["stage_ms"]["tracking"] = frames ? trackMs / double(frames) : 0.0;
    for (const auto& [k, n] : falseBy) j["false_reports_on"][k] = n;
    writeFileAtomically(jsonOut, j.dump(1) + "\n");
  }
  if (!falseOut.empty()) writeFileAtomically(falseOut, falseCsv.str());
  if (!birthsOut.empty()) writeFileAtomically(birthsOut, birthsCsv.str());
  return 0;
}

namespace {

// What train-rejector and train-baseline take: a labelled source, -o, a
// name, and the pipeline options (default split: train); every n-th frame
// and the frame limit go straight into the trainer's options `t`
// (RejectorTraining, WindowTraining).
struct TrainerArgs {
  PipelineOptions pipeline;
  std::string source, out, name;
  std::vector<SequenceOpener> sequences;
};

template <class Training>
TrainerArgs trainerArgs(const std::vector<std::string>& args, const std::string& cmd, Training& t) {
  TrainerArgs r;
  r.pipeline.split = armi::Split::Train;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (pipelineOption(args, i, r.pipeline, cmd)) continue;
    const std::string& a = args[i];
    if ((a == "-o" || a == "--out") && i + 1 < args.size())
      r.out = args[++i];
    else if (a == "--name" && i + 1 < args.size())
      r.name = args[++i];
    else if (a == "--every" && i + 1 < args.size())
      t.every = int(parseNumber(a, args[++i], 1, 100000));
    else if (!a.starts_with("-") && r.source.empty())
      r.source = a;
    else
      usageError(cmd + ": unknown option '" + a + "'");
  }
  if (r.source.empty() || r.out.empty())
    usageError("usage: adhuc " + cmd +
               " SOURCE -o MODEL.json [--every N] [--name NAME] [--split train|test|all]");
  r.sequences = limit(openSequences(r.source, r.pipeline.split), r.pipeline);
  if (r.sequences.empty()) usageError(cmd + ": '" + r.source + "' holds no sequence");
  t.maxFrames = r.pipeline.maxFrames;
  return r;
}

}  // namespace

int cmdTrainRejector(const std::vector<std::string>& args) {
  localization::RejectorTraining t;
  // --negatives-beside-people: tried and not kept (docs/localization.md), so
  // only on request; the shipped model is trained without it.
  std::vector<std::string> rest, nobody;
  bool besidePeople = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--negatives-beside-people")
      besidePeople = true;
    else if (a == "--depth")
      t.window = localization::depthWindow();
    else if (a == "--nobody" && i + 1 < args.size())
      nobody.push_back(args[++i]);
    else if (a == "--nobody")
      usageError("train-rejector: --nobody needs a source");
    else
      rest.push_back(a);
  }
  const TrainerArgs r = trainerArgs(rest, "train-rejector", t);
  const auto& sequences = r.sequences;
  localization::RejectorSamples samples;
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    auto src = sequences[s].open();
    // The simulator knows what each pixel shows: with --negatives-beside-people
    // the room and furniture beside people become negatives too.
    const FrameSource* labelled = src->pixelObjectLabels() ? src.get() : nullptr;
    localization::PixelLabels labels;
    if (labelled && besidePeople) labels = [labelled] { return labelled->pixelObjectLabels(); };
    if (besidePeople && !labelled)
      usageError(
          "train-rejector: --negatives-beside-people needs a simulated source (sim:...), "
          "which says what each pixel shows; " +
          sequences[s].name + " does not");
    localization::collectRejectorSamples(*src, t, samples, labels);
    std::cerr << "\rtrain-rejector: " << (s + 1) << "/" << sequences.size() << " sequences, "
              << samples.positives << " positives, " << samples.negatives << " negatives"
              << std::flush;
  }
  // Recordings of rooms without people: every candidate a negative.
  localization::RejectorTraining empty = t;
  empty.nobodyInView = true;
  empty.every = 1;  // such recordings are short: every frame
  for (const std::string& spec : nobody)
    for (const auto& s : openSequences(spec)) {
      auto src = s.open();
      localization::collectRejectorSamples(*src, empty, samples);
      std::cerr << "\rtrain-rejector: " << s.name << " (nobody in view), " << samples.negatives
                << " negatives" << std::flush;
    }
  std::cerr << "\n";
  const auto trained =
      localization::trainRejector(samples, t, r.name.empty() ? "trained on " + r.source : r.name);
  trained.model.save(r.out);
  const bool depth = t.window.input == localization::WindowInput::Depth;
  std::cout << r.out << (depth ? ": depth-only frames' rejector, " : ": HOG rejector, ")
            << samples.frames << " frames, " << samples.positives << " positives, "
            << samples.negatives << " negatives (" << samples.negativesBesidePeople
            << " of them beside people), " << samples.augmented
            << " of all made from positives, " << samples.ignored << " left out, threshold "
            << trained.model.threshold << ", training precision " << trained.trainPrecision
            << ", recall " << trained.trainRecall << "\n";
  return 0;
}

int cmdTrainBaseline(const std::vector<std::string>& args) {
  localization::WindowTraining t;
  const TrainerArgs r = trainerArgs(args, "train-baseline", t);
  const auto& sequences = r.sequences;
  const std::string modelName = r.name.empty() ? "windows trained on " + r.source : r.name;
  // Dalal and Triggs' two rounds: positives and random negatives, then the
  // first model's hard negatives added and the SVM trained again.
  localization::WindowSamples samples;
  for (int round = 0; round < 2; ++round) {
    const localization::HogModel first =
        round == 0 ? localization::HogModel{}
                   : localization::trainWindowModel(samples, t, modelName);
    for (std::size_t s = 0; s < sequences.size(); ++s) {
      auto src = sequences[s].open();
      localization::collectWindowSamples(*src, t, samples, round == 0 ? nullptr : &first);
      std::cerr << "\rtrain-baseline: round " << (round + 1) << ", " << (s + 1) << "/"
                << sequences.size() << " sequences, " << samples.positives << " positives, "
                << samples.negatives << " negatives (" << samples.hardNegatives << " hard)"
                << std::flush;
    }
    std::cerr << "\n";
  }
  const localization::HogModel model = localization::trainWindowModel(samples, t, modelName);
  std::int64_t tp = 0, fp = 0;
  for (std::size_t i = 0; i < samples.x.size(); ++i)
    if (model.score(samples.x[i]) >= model.threshold) ++(samples.y[i] == 1 ? tp : fp);
  model.save(r.out);
  std::cout << r.out << ": baseline window model, " << samples.frames
            << " frames over both rounds, " << samples.positives << " positives, "
            << samples.negatives << " negatives (" << samples.hardNegatives
            << " hard), training recall "
            << double(tp) / double(std::max<std::int64_t>(1, samples.positives))
            << ", false positives " << fp << "\n";
  return 0;
}

}  // namespace adhuc::cli
