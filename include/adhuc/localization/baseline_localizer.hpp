#pragma once
// The paper's baseline localizer (its compared representations, Table I):
// Dalal-Triggs HOG sliding windows over the whole color image at a fixed
// budget of windows (the paper's baselines use 800), with a window model
// trained on simulated scenes the way Dalal and Triggs trained theirs
// (`adhuc train-baseline`, the default) or OpenCV's pedestrian model (for
// real video). Each detection becomes a candidate of the same type as the
// AdHuC localizer's: its depth pixels near the box's median depth, so that
// the tracker and the later stages take either. Depth-only frames: no
// detections.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/localization/localizer.hpp"

namespace adhuc::localization {

// Who finds the people: the engine's localizer (depth of interest and the
// rejector cascade) or this baseline. "adhuc" and "baseline" on the command
// line (--localizer) and in model files.
enum class LocalizerKind { AdHuC, Baseline };
std::string localizerKindName(LocalizerKind kind);
// Throws InvalidArgument naming the known ones.
LocalizerKind localizerKindNamed(const std::string& name);

// The sliding-window person models: "sim" (the default, trained on the
// simulated benchmark's training scenes, models/README.md), "opencv"
// (cv::HOGDescriptor::getDefaultPeopleDetector, trained on INRIA
// photographs) or a file written by `adhuc train-baseline`. InvalidArgument
// or DataError naming the spec or file; a model that is not an unmasked
// Dalal-Triggs window is refused by name.
std::shared_ptr<const HogModel> simWindowModel();
std::shared_ptr<const HogModel> windowModelFromSpec(const std::string& spec);

// One scored window of the search, in frame pixels.
struct ScoredWindow {
  double score = 0;
  Rect box;
};

// The search's scales for a frame and window size: the frame shrunk by
// first x step^k, k = 0, 1, ..., while the window fits.
std::vector<double> searchScales(int frameWidth, int frameHeight, int windowWidth, int windowHeight,
                                 double first, double step);

class BaselineLocalizer {
 public:
  struct Parameters {
    int windows = 800;  // the budget over all scales (paper)
    // Scales: the image is shrunk by scaleStep^k, k = 0, 1, ..., while a
    // model window fits; the stride (a multiple of 8) is the smallest that
    // keeps the total within the budget.
    double firstScale = 1.5, scaleStep = 1.15;  // people 144 px tall (about 6 m) and nearer
    // A detection more than this share of whose box lies inside a stronger
    // one's is dropped (non-maximum suppression).
    double groupOverlap = 0.5;
    float depthBandM = 0.4f;  // a detection's points: within this of its median depth
    int gridStep = 2;
    // The window model; its threshold is the hit threshold. Null: simWindowModel().
    std::shared_ptr<const HogModel> model;
  };
  BaselineLocalizer();
  explicit BaselineLocalizer(Parameters p);
  LocalizationResult localize(const RgbdFrame& frame);
  // Every window of the search scoring at least `threshold`, before the
  // non-maximum suppression (training mines its hard negatives here).
  std::vector<ScoredWindow> scoredWindows(const Image<Rgb8>& color, double threshold);
  int stride() const { return stride_; }  // chosen for the last frame size
  std::int64_t windowsPerFrame() const { return windowsPerFrame_; }
  const HogModel& model() const { return *p_.model; }

 private:
  Parameters p_;
  std::vector<float> detector_;  // weights, then the bias (cv::HOGDescriptor's layout)
  int stride_ = 8, width_ = 0, height_ = 0;
  std::int64_t windowsPerFrame_ = 0;
};

// The localizer a kind names, with the one rule for frames without color:
// the baseline's HOG needs color, so with `engineOnDepthOnly` a depth-only
// frame goes to the engine's localizer (recognition: training, eval and run
// find a model's people the same way, so a whole-frame representation can be
// trained and tested on depth-only data such as UTD-MHAD); without it the
// baseline answers as it is, with no detections (the localization commands,
// which measure the baseline itself).
class SelectedLocalizer {
 public:
  SelectedLocalizer(LocalizerKind kind, const Localizer::Parameters& engine, bool engineOnDepthOnly,
                    const BaselineLocalizer::Parameters& baseline = {});
  LocalizationResult localize(const RgbdFrame& frame);
  LocalizerKind kind() const noexcept {
    return baseline_ ? LocalizerKind::Baseline : LocalizerKind::AdHuC;
  }
  const BaselineLocalizer* baseline() const noexcept { return baseline_ ? &*baseline_ : nullptr; }
  // The engine's localizer, if this one has it (null for the baseline alone).
  const Localizer* engine() const noexcept { return engine_ ? &*engine_ : nullptr; }

 private:
  std::optional<BaselineLocalizer> baseline_;
  std::optional<Localizer> engine_;
};

}  // namespace adhuc::localization
