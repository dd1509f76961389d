#pragma once
// The paper's baseline localizer (its compared representations, Table I):
// Dalal-Triggs HOG sliding windows over the whole color image, with OpenCV's
// pedestrian model, at a fixed budget of windows (the paper's baselines use
// 800). Each detection becomes a candidate of the same type as the AdHuC
// localizer's: its depth pixels near the box's median depth, so that the
// tracker and the later stages take either. Depth-only frames: no detections.
#include <cstdint>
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

}  // namespace adhuc::localization
