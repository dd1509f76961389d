#pragma once
// What the pipeline commands (track, eval-tracking, train-rejector,
// features) share: their common options, the localizer choice, and the loop
// that runs localization and tracking over one sequence.
#include <algorithm>
#include <chrono>
#include <opencv2/core.hpp>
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
  std::string rejector = "sim";       // HogModel::fromSpec, or "none"
  std::string baselineModel = "sim";  // --baseline-model: localization::windowModelFromSpec
  bool baseline = false;              // --localizer baseline: HOG sliding windows
  bool localizerGiven = false;        // --localizer was given (eval: else the model's)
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
    o.maxFrames = std::int64_t(parseNumber(a, value()));
  } else if (a == "--confirm") {
    o.confirm = int(std::clamp<std::uint64_t>(parseNumber(a, value()), 1, 1000));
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
  } else if (a == "--birth-margin") {
    const double m = parseReal(cmd + ": " + a, value());
    if (m < 0 || m > 10) usageError(cmd + ": " + a + " needs a HOG margin from 0 (off) to 10");
    o.birthHogMargin = float(m);
  } else if (a == "--sequences") {
    o.maxSequences = std::size_t(parseNumber(a, value()));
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

// A sequence of fewer frames than the confirmation needs (one point cloud)
// reports what it sees at once.
inline Tracker::Parameters trackerParameters(const PipelineOptions& o, const SequenceOpener& s) {
  Tracker::Parameters p;
  if (o.confirm > 0) p.confirmFrames = o.confirm;
  if (o.hiddenBirthDepthM) p.hiddenBirthDepthM = *o.hiddenBirthDepthM;
  // Its default is in the shipped model's score units; other models' scores
  // have their own scale, so it applies to them only when given.
  if (o.birthHogMargin)
    p.birthHogMargin = *o.birthHogMargin;
  else if (o.rejector != "sim")
    p.birthHogMargin = 0;
  if (s.frames && *s.frames < p.confirmFrames)
    p.confirmFrames = int(std::max<std::int64_t>(1, *s.frames));
  return p;
}

// The localizer the options name (--localizer). `engineOnDepthOnly`: as
// localization::SelectedLocalizer; run passes true (people found as for its
// model's training), the localization commands false (the baseline as it is).
// The baseline's parameters (its window model, --baseline-model).
inline localization::BaselineLocalizer::Parameters baselineParameters(const PipelineOptions& o) {
  localization::BaselineLocalizer::Parameters p;
  p.model = localization::windowModelFromSpec(o.baselineModel);
  return p;
}

// A model trained on people the baseline found is run with the same window
// model (eval, run): a different one finds other people, so it is refused,
// naming both, rather than run quietly. The baseline runs only on frames with
// color (SelectedLocalizer sends depth-only ones to the engine's localizer),
// so the refusal is this message, given with the first frame that has color
// (refuseWhereTheBaselineRuns): on a depth-only input such as UTD-MHAD the
// window model is never used, and any runs. Nothing when they agree.
inline std::optional<std::string> baselineModelMismatch(const PipelineOptions& o,
                                                        const recognition::ActivityModel& m,
                                                        localization::LocalizerKind used) {
  if (used != localization::LocalizerKind::Baseline ||
      m.localizer != localization::LocalizerKind::Baseline)
    return std::nullopt;
  const auto given = localization::windowModelFromSpec(o.baselineModel);
  // By what the windows compute where the model recorded it; older files
  // recorded only the name.
  const bool same = m.baselineModelFingerprint.empty()
                        ? given->name == m.baselineModel
                        : given->fingerprint() == m.baselineModelFingerprint;
  if (same) return std::nullopt;
  auto named = [](const std::string& name, const std::string& fingerprint) {
    return "'" + name + "'" + (fingerprint.empty() ? "" : " (fingerprint " + fingerprint + ")");
  };
  return "the model was trained on people the baseline found with window model " +
         named(m.baselineModel, m.baselineModelFingerprint) + ", and --baseline-model " +
         o.baselineModel + " is " + named(given->name, given->fingerprint()) +
         "; pass the model it was trained with (opencv, sim or its file)";
}

// Throws InvalidArgument with `mismatch` (baselineModelMismatch) if `frame`,
// of `sequence`, is one the baseline would run on.
inline void refuseWhereTheBaselineRuns(const std::optional<std::string>& mismatch,
                                       const RgbdFrame& frame, const std::string& sequence) {
  if (mismatch && frame.hasColor())
    throw InvalidArgument(*mismatch + " (" + sequence + " frame " + std::to_string(frame.index) +
                          " has color, where the baseline runs)");
}

inline localization::SelectedLocalizer selectedLocalizer(const PipelineOptions& o,
                                                         const Localizer::Parameters& p,
                                                         bool engineOnDepthOnly = false) {
  return localization::SelectedLocalizer(
      o.baseline ? localization::LocalizerKind::Baseline : localization::LocalizerKind::AdHuC, p,
      engineOnDepthOnly,
      o.baseline ? baselineParameters(o) : localization::BaselineLocalizer::Parameters{});
}

// A parameter for messages: "0.5 m", "3x", or "off" for 0.
inline std::string valueOrOff(float v, const char* unit) {
  if (!(v > 0)) return "off";
  std::ostringstream s;
  s << v << unit;
  return s.str();
}
inline std::string metresOrOff(float m) { return valueOrOff(m, " m"); }

inline std::string describe(const localization::SelectedLocalizer& l) {
  if (const auto* b = l.baseline())
    return "baseline HOG sliding windows (model: " + b->model().name + ", fingerprint " +
           b->model().fingerprint() + ", " + std::to_string(b->windowsPerFrame()) +
           " windows per frame, stride " + std::to_string(b->stride()) + ")";
  const auto& p = l.engine()->parameters();
  return std::string("AdHuC, HOG rejector: ") +
         (l.engine()->hogModel() ? l.engine()->hogModel()->name : "none") +
         ", body depth cut: " + metresOrOff(p.bodyDepthM) +
         ", last-person merge: " + metresOrOff(p.lastPersonMergeM) +
         ", sudden-join cut: " + valueOrOff(p.suddenGrowthFactor, "x");
}

inline Localizer::Parameters localizerParameters(const PipelineOptions& o) {
  Localizer::Parameters p;
  if (o.rejector == "none") {
    p.useHog = false;
  } else {
    p.hog = std::make_shared<const localization::HogModel>(
        localization::HogModel::fromSpec(o.rejector));
  }
  if (o.bodyDepthM) p.bodyDepthM = *o.bodyDepthM;
  if (o.lastPersonMergeM) p.lastPersonMergeM = *o.lastPersonMergeM;
  if (o.suddenGrowthFactor) p.suddenGrowthFactor = *o.suddenGrowthFactor;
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
  const localization::LocalizationResult& loc;
  const std::vector<AffiliationRegion>& regions;
  double localizeMs = 0, trackMs = 0;
  const Tracker& tracker;  // after this frame
};

// Opens one sequence, runs the localizer and the tracker over its frames (at
// most o.maxFrames), and hands each frame to `use`. `check` sees each frame
// before it is processed (to refuse it). Returns the localizer's description
// and the tracker's hidden-birth depth and birth margin.
template <typename Check, typename Use>
std::string runSequence(const SequenceOpener& seq, const PipelineOptions& o,
                        const Localizer::Parameters& lp, Check&& check, Use&& use) {
  auto src = seq.open();
  auto localizer = selectedLocalizer(o, lp);
  Tracker tracker(trackerParameters(o, seq));
  for (std::int64_t n = 0; o.maxFrames < 0 || n < o.maxFrames; ++n) {
    auto f = src->next();
    if (!f) break;
    check(*f, *src);
    const auto t0 = std::chrono::steady_clock::now();
    const auto loc = localizer.localize(*f);
    const auto t1 = std::chrono::steady_clock::now();
    const auto regions = tracker.update(*f, loc);
    const double trackMs = msSince(t1);
    use(FrameRun{n, *f, loc, regions, std::chrono::duration<double, std::milli>(t1 - t0).count(),
                 trackMs, tracker},
        *src);
  }
  return describe(localizer) +
         ", hidden birth: " + metresOrOff(tracker.parameters().hiddenBirthDepthM) +
         ", birth margin: " + valueOrOff(tracker.parameters().birthHogMargin, "");
}

}  // namespace adhuc::cli
