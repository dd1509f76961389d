#pragma once
// The paper's frame flow, written once (METHOD.md sec. 1-5): localize the
// people of a frame (depth of interest and the rejector cascade), track them
// into affiliation regions, detect and describe features inside each region,
// give each feature its codebook word, keep each person's words over a
// sliding window, and let the chi-squared SVMs say what each person does.
// Every command of `adhuc`, the benchmarks and the instance collection run
// this class; docs/library.md is its user guide.
//
//   auto backend = adhuc::makeBackend(adhuc::DeviceSelection::fromEnvironment());
//   const auto model = adhuc::recognition::ActivityModel::load(file);
//   adhuc::Pipeline pipeline(model, *backend);
//   while (auto frame = source->next())
//     for (const auto& person : pipeline.process(*frame).people) ...
//
// Threads: one Pipeline is used by one thread at a time (its own worker, with
// `threads = 2`, is internal). Several Pipelines may run at once in one
// process, each with its own Backend (a Backend serves one thread; several
// Backends may share one OpenCL device: docs/library.md).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/features/feature_extractor.hpp"
#include "adhuc/features/representation.hpp"
#include "adhuc/frame.hpp"
#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/tracking/tracker.hpp"

namespace adhuc {

class Backend;
namespace recognition {
struct ActivityModel;
}

struct PipelineParameters {
  // Who finds the people. Unset: the localizer the model was trained with
  // (ActivityModel::localizer), the engine's own without a model.
  std::optional<localization::LocalizerKind> localizer;
  // The engine's localizer (AdHuC). Its `hog` null: the shipped HOG
  // rejector (HogModel::simDefault); useHog false: no HOG stage.
  localization::Localizer::Parameters engine;
  // The paper's baseline (HOG sliding windows; model null: the shipped
  // window model). A model trained on the baseline's people is refused with
  // another window model (at the first frame with color, where it runs).
  localization::BaselineLocalizer::Parameters baseline;
  // The baseline needs color: on a depth-only frame the engine's localizer
  // finds the people (true, as recognition always ran), or nobody (false,
  // the baseline as it is: what eval-tracking measures of it).
  bool engineOnDepthOnly = true;
  tracking::Tracker::Parameters tracker;
  // Tracker::Parameters::birthHogMargin is in the score units of the HOG
  // rejector's model. Unset: tracker.birthHogMargin with the shipped
  // rejector, 0 (off) with any other model; set: this value.
  std::optional<float> birthHogMargin;
  // The input's length in frames where it is known before it is read
  // (SequenceOpener::frames). An input shorter than tracker.confirmFrames
  // (one point cloud) confirms a person in as many frames as it has, so that
  // it reports what it sees. Unset: a stream of unknown length.
  std::optional<std::int64_t> sourceFrames;
  // Without a model, the feature stage (with a model: the model's). Unset:
  // AdHuC with the paper's parameters. A model and a representation other
  // than the model's are refused.
  std::optional<features::Representation> representation;
  features::HumanCenteredFeatures::Parameters features;
  // Without a model: false gives localization and tracking only.
  bool extractFeatures = true;
  // Frames of features each decision is taken over: 3 s at 30 Hz.
  int windowFrames = 90;
  // A person out of view for a whole window (and the features' latency) is
  // forgotten, with their words and last activity: a live stream may run for
  // days and meet many people. False: a recording keeps everyone it met.
  bool forgetUnseen = false;
  // 1, or 2: localization and tracking of frame t+1 run on a worker thread
  // while features and recognition of frame t run on the caller's (push());
  // results are the same, byte for byte, in frame order.
  int threads = 1;
};

// tentative: found, not yet confirmed (Tracker::Parameters::confirmFrames);
// confirmed: in view this frame; lost: confirmed, missed for a few frames,
// may be re-identified.
enum class TrackState { Tentative, Confirmed, Lost };
const char* trackStateName(TrackState state);

struct PersonActivity {
  std::string label;           // the model's activity; empty: no decision yet
  std::vector<double> scores;  // SVM decision value per ActivityModel::activities
  int windowFeatures = 0;      // the features the decision was taken over
  // How much of the window the person's features span, in [0, 1]: the frames
  // from the oldest feature in the window to this frame, over windowFrames.
  double windowFill = 0;
};

struct PersonResult {
  int id = 0;
  TrackState state = TrackState::Tentative;
  localization::Vec3 position{};  // the track's centroid, metres, camera frame
  // Index into FrameResult::regions: confirmed and in view; -1 otherwise.
  int region = -1;
  // With a model, for people in view: their current activity.
  std::optional<PersonActivity> activity;
};

// Each stage's own clock, ms. featuresMs includes making the frame's channel
// samples, which the front half does (with threads = 2, beside the back half).
struct StageTimes {
  double localizeMs = 0, trackMs = 0, featuresMs = 0, recognizeMs = 0;
  double totalMs() const { return localizeMs + trackMs + featuresMs + recognizeMs; }
};

struct FrameResult {
  std::int64_t frame = 0;  // RgbdFrame::index
  double timestampS = 0;
  // Every track the tracker holds: the confirmed people in view first (in the
  // order of `regions`), then tentative and lost ones.
  std::vector<PersonResult> people;
  std::vector<tracking::AffiliationRegion> regions;  // the people in view: A_h(t)
  // The features that came out with this frame: those of frame
  // frame - latencyFrames() (features::Feature::frame says which).
  std::vector<features::Feature> features;
  localization::LocalizationResult localization;  // candidates, rejections, stage times
  StageTimes ms;
  // push() hands the frame back with its result; empty from process().
  std::optional<RgbdFrame> input;
};

// Why a model trained on the people the baseline found (ActivityModel::
// localizer) may not run with `used`, whose window model finds other people;
// nothing when they agree (by fingerprint, or by name in older model files)
// or when the model's people were found by the engine.
std::optional<std::string> windowModelMismatch(const recognition::ActivityModel& model,
                                               const localization::BaselineLocalizer& used);

class Pipeline {
 public:
  // Localization, tracking and (unless parameters.extractFeatures is false)
  // features; no activities. `backend` must outlive the pipeline.
  explicit Pipeline(Backend& backend, PipelineParameters parameters = {});
  // The whole flow with a trained model (copied, so it may go).
  Pipeline(const recognition::ActivityModel& model, Backend& backend,
           PipelineParameters parameters = {});
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // One frame in, its result out. Frames must come in order and be of the
  // first frame's size (InvalidArgument naming the frame otherwise); a frame
  // without depth is refused likewise. Not while frames are in flight.
  FrameResult process(const RgbdFrame& frame);
  // The streaming form: with threads = 1 the result of this frame, with 2
  // that of the frame before (nothing for the first). flush() gives the
  // frame still in flight, if any. What one of them throws leaves the
  // pipeline unusable for further frames.
  std::optional<FrameResult> push(RgbdFrame frame);
  std::optional<FrameResult> flush();
  // Forgets tracks, planes, feature history and windows (a new sequence).
  void reset();

  // Builds every kernel the stream will launch before its first frame: a
  // Pipeline of its own, on the same Backend with the same model and
  // parameters, runs the built-in simulated scene (three players, 640x480)
  // until a frame's people have features and activities, and a few frames
  // more (at most maxFrames). A device builds a kernel at its first launch
  // (PoCL: about 200 ms in all, six frames of a 30 Hz camera, all on one
  // frame), so a live stream would otherwise drop frames at its start
  // (docs/ros.md). This pipeline's own state is untouched. Returns the
  // frames it ran. Without a model or features, or on the CPU reference
  // (which builds nothing), nothing runs (returns 0).
  int warmUp(int maxFrames = 150) const;

  // Features of frame t come out with frame t + latencyFrames().
  int latencyFrames() const noexcept;
  const PipelineParameters& parameters() const noexcept;
  const localization::SelectedLocalizer& localizer() const noexcept;
  const tracking::Tracker& tracker() const noexcept;
  bool hasModel() const noexcept;
  // The model's activities (class index = position); empty without a model.
  const std::vector<std::string>& activities() const noexcept;
  // "AdHuC, HOG rejector: sim, ..." or the baseline's windows: for reports.
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adhuc
