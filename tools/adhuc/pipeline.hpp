#pragma once
// What the pipeline commands share: their common options and how they become
// the library's PipelineParameters (adhuc/pipeline.hpp, where the frame flow
// itself lives), and the loop that runs a Pipeline over one sequence.
#include <algorithm>
#include <chrono>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "adhuc/adhuc.hpp"
#include "tools/adhuc/commands.hpp"

namespace adhuc::cli {

using localization::Localizer;
using tracking::AffiliationRegion;
using tracking::Tracker;

struct PipelineOptions {
  std::string rejector = "sim";             // HogModel::fromSpec, or "none"
  std::string depthRejector = "sim-depth";  // --depth-rejector: the same for depth-only frames
  std::string baselineModel = "sim";        // --baseline-model: localization::windowModelFromSpec
  bool baseline = false;                    // --localizer baseline: HOG sliding windows
  bool localizerGiven = false;              // --localizer was given (eval: else the model's)
  bool paperLocalizers = false;  // --localizer paper (train, eval, compare): Table I's protocol
  std::int64_t maxFrames = -1;   // per sequence
  std::size_t maxSequences = 0;  // 0: all
  int confirm = -1;              // Tracker::Parameters::confirmFrames; -1: its default
  // The engine localizer's person-aware segmentation (not in the paper;
  // docs/localization.md): Localizer::Parameters::bodyDepthM and
  // lastPersonMergeM, 0 turns each off; unset: the defaults.
  std::optional<float> bodyDepthM, lastPersonMergeM;
  // Localizer::Parameters::suddenGrowthFactor, 0 turns it off.
  std::optional<float> suddenGrowthFactor;
  // Localizer::Parameters::contactSlices, 0 turns it off.
  std::optional<int> contactSlices;
  // Localizer::Parameters::fragmentShare, 0 turns it off.
  std::optional<float> fragmentShare;
  // Tracker::Parameters::hiddenBirthDepthM; unset: its default.
  std::optional<float> hiddenBirthDepthM;
  // Tracker::Parameters::birthHogMargin; unset: its default, 0 off.
  std::optional<float> birthHogMargin;
  std::optional<armi::Split> split;
};

// Options shared by the three commands; returns false if `a` is not one.
inline bool pipelineOption(const std::vector<std::string>& args, std::size_t& i, PipelineOptions& o,
                           const std::string& cmd) {
  const std::string& a = args[i];
  auto value = [&]() -> const std::string& {
    if (i + 1 >= args.size()) usageError(cmd + ": " + a + " needs a value");
    return args[++i];
  };
  if (a == "--rejector") {
    o.rejector = value();
  } else if (a == "--depth-rejector") {
    o.depthRejector = value();
  } else if (a == "--baseline-model") {
    o.baselineModel = value();
  } else if (a == "--localizer") {
    const std::string& v = value();
    // "paper": each representation the people finder Table I gave it
    // (features::paperLocalizer); only where representations are trained.
    const bool recognition = cmd == "train" || cmd == "eval" || cmd == "compare";
    if (v != "adhuc" && v != "baseline" && !(recognition && v == "paper"))
      usageError(cmd + ": --localizer needs adhuc or baseline" + (recognition ? " or paper" : ""));
    o.baseline = v == "baseline";
    o.paperLocalizers = v == "paper";
    o.localizerGiven = true;
  } else if (a == "--frames") {
    o.maxFrames = std::int64_t(parseNumber(a, value(), 1, kMaxFrames));
  } else if (a == "--confirm") {
    o.confirm = int(parseNumber(a, value(), 1, 1000));
  } else if (a == "--body-depth" || a == "--last-person-merge" || a == "--hidden-birth") {
    const double m = parseReal(cmd + ": " + a, value());
    if (m < 0 || m > 10) usageError(cmd + ": " + a + " needs metres from 0 (off) to 10");
    (a == "--body-depth"          ? o.bodyDepthM
     : a == "--last-person-merge" ? o.lastPersonMergeM
                                  : o.hiddenBirthDepthM) = float(m);
  } else if (a == "--sudden-growth") {
    const double f = parseReal(cmd + ": " + a, value());
    if (!(f == 0 || (f >= 1 && f <= 100)))
      usageError(cmd + ": " + a + " needs a factor from 1 to 100, or 0 (off)");
    o.suddenGrowthFactor = float(f);
  } else if (a == "--contact-slices") {
    o.contactSlices = int(parseNumber(a, value(), 0, 10));
  } else if (a == "--fragment-share") {
    const double f = parseReal(cmd + ": " + a, value());
    if (!(f >= 0 && f < 1)) usageError(cmd + ": " + a + " needs a share from 0 (off) to below 1");
    o.fragmentShare = float(f);
  } else if (a == "--birth-margin") {
    const double m = parseReal(cmd + ": " + a, value());
    if (m < 0 || m > 10) usageError(cmd + ": " + a + " needs a HOG margin from 0 (off) to 10");
    o.birthHogMargin = float(m);
  } else if (a == "--sequences") {
    o.maxSequences = std::size_t(parseNumber(a, value(), 1, 1000000));
  } else if (a == "--split") {
    const std::string& s = value();
    if (s == "train")
      o.split = armi::Split::Train;
    else if (s == "test")
      o.split = armi::Split::Test;
    else if (s == "all")
      o.split.reset();
    else
      usageError(cmd + ": --split needs train, test or all");
  } else {
    return false;
  }
  return true;
}

inline std::vector<SequenceOpener> limit(std::vector<SequenceOpener> s, const PipelineOptions& o) {
  if (o.maxSequences && s.size() > o.maxSequences) s.resize(o.maxSequences);
  return s;
}

inline Localizer::Parameters localizerParameters(const PipelineOptions& o) {
  Localizer::Parameters p;
  if (o.rejector == "none") {
    p.useHog = false;
  } else {
    p.hog = std::make_shared<const localization::HogModel>(
        localization::HogModel::fromSpec(o.rejector));
  }
  if (o.depthRejector == "none") {
    p.useDepthHog = false;
  } else {
    p.depthHog = std::make_shared<const localization::HogModel>(
        localization::HogModel::fromSpec(o.depthRejector));
    if (p.depthHog->window.input != localization::WindowInput::Depth)
      usageError("--depth-rejector: " + o.depthRejector +
                 " reads color; it needs a model trained with train-rejector --depth");
  }
  if (o.bodyDepthM) p.bodyDepthM = *o.bodyDepthM;
  if (o.lastPersonMergeM) p.lastPersonMergeM = *o.lastPersonMergeM;
  if (o.suddenGrowthFactor) p.suddenGrowthFactor = *o.suddenGrowthFactor;
  if (o.contactSlices) p.contactSlices = *o.contactSlices;
  if (o.fragmentShare) p.fragmentShare = *o.fragmentShare;
  return p;
}

// The library's parameters for the options. The localizer is set where
// --localizer names one (adhuc or baseline), else left to the model (eval,
// run) or the engine's; `localization`: the localization commands (track,
// eval-tracking, features, the rejector trainers) run the baseline as it is,
// on color frames only, where recognition sends depth-only frames to the
// engine's localizer. A --baseline-model is read at once (a bad file is
// refused before any work); the default is the library's (the shipped one).
inline PipelineParameters pipelineParameters(const PipelineOptions& o, bool localization) {
  PipelineParameters p;
  p.engine = localizerParameters(o);
  if (localization || (o.localizerGiven && !o.paperLocalizers))
    p.localizer =
        o.baseline ? localization::LocalizerKind::Baseline : localization::LocalizerKind::AdHuC;
  if (o.baselineModel != "sim")
    p.baseline.model = localization::windowModelFromSpec(o.baselineModel);
  p.engineOnDepthOnly = !localization;
  if (o.confirm > 0) p.tracker.confirmFrames = o.confirm;
  if (o.hiddenBirthDepthM) p.tracker.hiddenBirthDepthM = *o.hiddenBirthDepthM;
  p.birthHogMargin = o.birthHogMargin;
  return p;
}

inline cv::Scalar idColor(int id) {
  static const cv::Scalar palette[] = {{60, 180, 75},  {48, 130, 245}, {25, 225, 255},
                                       {200, 130, 0},  {180, 30, 145}, {240, 240, 70},
                                       {230, 50, 240}, {60, 20, 220},  {128, 128, 0}};
  return palette[std::size_t(id) % (sizeof palette / sizeof palette[0])];
}

// The frame as a BGR picture: its color, or its depth in grey for a
// depth-only source (near is bright).
inline cv::Mat frameImage(const RgbdFrame& f) {
  cv::Mat img(f.depthM.height(), f.depthM.width(), CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (f.hasColor()) {
        const Rgb8& p = f.color.at(x, y);
        row[x] = cv::Vec3b(p.b, p.g, p.r);
      } else {
        const float z = f.depthM.at(x, y);
        const auto g = std::uint8_t(z > 0 ? std::clamp(255.0f - z * 30.0f, 0.0f, 255.0f) : 0.0f);
        row[x] = cv::Vec3b(g, g, g);
      }
    }
  }
  return img;
}

inline double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// What one frame of a sequence gave, for the commands to use.
struct FrameRun {
  std::int64_t n = 0;  // position in the sequence
  const RgbdFrame& frame;
  const FrameResult& result;
  const Pipeline& pipeline;  // after this frame
};

// Opens one sequence, runs a Pipeline(`p`, its sourceFrames the sequence's)
// over its frames (at most o.maxFrames), and hands each frame to `use`.
// `check` sees each frame before it is processed (to refuse it). Returns the
// pipeline's description (Pipeline::describe).
template <typename Check, typename Use>
std::string runSequence(const SequenceOpener& seq, const PipelineOptions& o, PipelineParameters p,
                        Backend& backend, Check&& check, Use&& use) {
  auto src = seq.open();
  p.sourceFrames = seq.frames;
  Pipeline pipeline(backend, p);
  for (std::int64_t n = 0; o.maxFrames < 0 || n < o.maxFrames; ++n) {
    auto f = src->next();
    if (!f) break;
    check(*f, *src);
    const FrameResult r = pipeline.process(*f);
    use(FrameRun{n, *f, r, pipeline}, *src);
  }
  return pipeline.describe();
}

// The annotated picture of a frame: its features (of an earlier frame, drawn
// where they were), each person's box, id and activity.
inline cv::Mat annotated(const RgbdFrame& frame, const FrameResult& r) {
  cv::Mat img = frameImage(frame);
  for (const auto& f : r.features)
    cv::circle(img, cv::Point(f.x, f.y), std::max(2, f.region.side / 2), idColor(f.person), 1,
               cv::LINE_AA);
  for (const auto& person : r.people) {
    if (person.region < 0) continue;
    const auto& reg = r.regions[std::size_t(person.region)];
    const cv::Scalar c = idColor(reg.id);
    cv::rectangle(img, cv::Rect(reg.box.x, reg.box.y, reg.box.width, reg.box.height), c, 2);
    const std::string& activity = person.activity->label;
    std::ostringstream label;
    label << "#" << reg.id << " " << (activity.empty() ? "..." : activity.c_str());
    cv::putText(img, label.str(), cv::Point(reg.box.x + 2, std::max(14, reg.box.y - 5)),
                cv::FONT_HERSHEY_SIMPLEX, 0.6, c, 2);
  }
  cv::putText(img, "frame " + std::to_string(frame.index), cv::Point(6, img.rows - 8),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1);
  return img;
}

}  // namespace adhuc::cli
