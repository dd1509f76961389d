#pragma once
// The paper's baseline localizer (its compared representations, Table I):
// Dalal-Triggs HOG sliding windows over the whole color image, with OpenCV's
// pedestrian model, at a fixed budget of windows (the paper's baselines use
// 800). Each detection becomes a candidate of the same type as the AdHuC
// localizer's: its depth pixels near the box's median depth, so that the
// tracker and the later stages take either. Depth-only frames: no detections.
#include <cstdint>
#include <optional>
#include <string>

#include "adhuc/frame.hpp"
#include "adhuc/localization/localizer.hpp"

namespace adhuc::localization {

// Who finds the people: the engine's localizer (depth of interest and the
// rejector cascade) or this baseline. "adhuc" and "baseline" on the command
// line (--localizer) and in model files.
enum class LocalizerKind { AdHuC, Baseline };
std::string localizerKindName(LocalizerKind kind);
// Throws InvalidArgument naming the known ones.
LocalizerKind localizerKindNamed(const std::string& name);

class BaselineLocalizer {
 public:
  struct Parameters {
    int windows = 800;  // the budget over all scales (paper)
    // Scales: the image is shrunk by scaleStep^k, k = 0, 1, ..., while a
    // 64x128 window fits; the stride (a multiple of 8) is the smallest that
    // keeps the total within the budget.
    double firstScale = 1.5, scaleStep = 1.15;  // people 144 px tall (about 6 m) and nearer
    double hitThreshold = 0.0;                  // cv::HOGDescriptor::detect's default
    double groupOverlap = 0.5;  // detections overlapping more than this are one (IoU)
    float depthBandM = 0.4f;    // a detection's points: within this of its median depth
    int gridStep = 2;
  };
  BaselineLocalizer();
  explicit BaselineLocalizer(Parameters p);
  LocalizationResult localize(const RgbdFrame& frame);
  int stride() const { return stride_; }  // chosen for the last frame size
  std::int64_t windowsPerFrame() const { return windowsPerFrame_; }

 private:
  Parameters p_;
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
  SelectedLocalizer(LocalizerKind kind, const Localizer::Parameters& engine,
                    bool engineOnDepthOnly);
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
