#pragma once
// Training the baseline localizer's sliding-window person model
// (`adhuc train-baseline`) the way Dalal and Triggs trained theirs (CVPR
// 2005, sec. 3 and 6): positives are the labelled people, cropped with the
// person filling personFraction of a 64x128 window and also mirrored
// left-right; negatives are windows that hold no person, first drawn at
// random and then, in a second pass, the ones the first model scores highest
// (hard negatives, "retrained once"); a linear SVM over the windows' HOG.
// Why: OpenCV's pedestrian model, trained on photographs, finds a third of
// the simulated people (docs/localization.md), so on simulated data the
// compared representations would lose to their localizer, not their
// features. Decisions: docs/localization.md "Baseline localizer".
#include <cstdint>
#include <string>
#include <vector>

#include "adhuc/localization/baseline_localizer.hpp"
#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::localization {

struct WindowTraining {
  int every = 10;               // use every n-th frame
  std::int64_t maxFrames = -1;  // per sequence; -1: all
  // Positives: people at least this visible whose box does not touch the
  // image border (the whole body in view), at least minPersonPx tall.
  float minVisible = 0.9f;
  int minPersonPx = 48;
  float personFraction = 0.75f;  // Dalal and Triggs: 96 of 128 rows
  int randomNegativesPerFrame = 10;
  // Hard negatives: a frame's highest-scoring windows on no person, among
  // those inside the first model's margin (score above -1, where the hinge
  // loss of a negative is not zero, so each changes the second model).
  int hardNegativesPerFrame = 10;
  double hardNegativeScore = -1.0;
  // A window is a negative only if it holds less than this share of every
  // person's box (and so no person a detector should fire on).
  float maxPersonShare = 0.2f;
  std::uint64_t seed = 1;  // where the random negatives fall
  LinearSvmTraining svm;
  BaselineLocalizer::Parameters search;  // the scales and stride the negatives come from
};

struct WindowSamples {
  std::vector<std::vector<float>> x;
  std::vector<int> y;  // +1 person, -1 not
  std::int64_t frames = 0, positives = 0, negatives = 0, hardNegatives = 0;
};

// Adds one sequence's windows. Without `mining`: positives and random
// negatives; with it (the first round's model), the hard negatives only.
// DataError naming the source, frame and field if a used frame has no
// ground truth or no color.
void collectWindowSamples(FrameSource& source, const WindowTraining& options,
                          WindowSamples& samples, const HogModel* mining = nullptr);

// The linear SVM over the samples as a sliding-window model: a 64x128
// unmasked Dalal-Triggs window, threshold 0 (the SVM's own boundary, as
// Dalal and Triggs and OpenCV's detect use). InvalidArgument without
// positives or negatives.
HogModel trainWindowModel(const WindowSamples& samples, const WindowTraining& options,
                          const std::string& name);

// The person in a labelled box as a model window: the crop of the frame
// centred on the box whose height is personFraction of the window's (or, for
// a box wider than half its height, whose width is), resized with area
// filtering, the frame's edge pixels repeated beyond it.
Image<Rgb8> personWindow(const Image<Rgb8>& color, const Rect& box, float personFraction);

}  // namespace adhuc::localization
