#pragma once
// Training the HOG rejector from labelled sequences (`adhuc train-rejector`):
// every candidate the geometric stages produce becomes a window; those on a
// ground-truth person are positives, those far from every person negatives
// (the TV, furniture, the robot, walls), the rest (body parts, people mostly
// hidden) are left out; given what each pixel shows (the simulator's labels,
// `train-rejector --negatives-beside-people`), the room and furniture seen
// beside a person become negatives too (tried, not kept for the shipped
// model). Decisions: docs/localization.md.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "adhuc/localization/hog_rejector.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::localization {

struct RejectorTraining {
  // The engine's default window (color); depthWindow() trains a rejector
  // for depth-only frames, which needs no color.
  PersonWindow window;
  int every = 10;                  // use every n-th frame
  std::int64_t maxFrames = -1;     // per sequence; -1: all
  float positiveDistanceM = 0.3f;  // candidate centroid to the person's centroid
  float negativeDistanceM = 0.8f;  // negatives are farther than this from everyone
  float minVisible = 0.5f;         // positives: persons at least this visible
  // Only with pixel labels (collectRejectorSamples' pixelLabels): a
  // candidate nearer a person than negativeDistanceM but not a positive is
  // a negative when at most this share of its points show a person (a piece
  // of the room or furniture seen beside or behind someone, which the
  // distance rule alone never trains on; docs/localization.md).
  float maxPersonShareOfNegative = 0.1f;
  LinearSvmTraining svm;
  float targetRecall = 0.99f;  // the threshold keeps this share of training positives
  // Depth windows only (not in the paper; docs/localization.md "Depth-only
  // frames"): each positive also gives a positive cut off below a row (a
  // person at the frame's bottom edge or behind a desk: rows 36-71 of 96,
  // in turn) and two negatives, its silhouette's bounding rectangle
  // filled with its mean grey, whole and cut the same way (a door, a
  // cabinet, a box of a person's size: what a depth silhouette must not be
  // taken for, and what the simulator's rooms hardly have).
  bool augmentDepth = true;
  // The source shows nobody (a recording of an empty room): every candidate
  // is a negative, and frames need no ground truth.
  bool nobodyInView = false;
};

struct RejectorSamples {
  std::vector<std::vector<float>> x;
  std::vector<int> y;  // +1 person, -1 not
  std::int64_t frames = 0, positives = 0, negatives = 0, ignored = 0;
  std::int64_t negativesBesidePeople = 0;  // of negatives: the ones the pixels' labels gave
  std::int64_t augmented = 0;              // of positives and negatives: made by augmentDepth
};

// What each pixel of the frame last read from the source shows: a label >= 0
// is a person, < 0 anything else (sim::ObjectLabel); null when unknown.
using PixelLabels = std::function<const Image<std::int8_t>*()>;

// Adds the samples of one sequence; DataError if a used frame has no ground
// truth. With pixelLabels (the simulator's), the negatives beside people too.
void collectRejectorSamples(FrameSource& source, const RejectorTraining& options,
                            RejectorSamples& samples, const PixelLabels& pixelLabels = {});

struct TrainedRejector {
  HogModel model;
  double trainPrecision = 0, trainRecall = 0;  // at the chosen threshold
};
TrainedRejector trainRejector(const RejectorSamples& samples, const RejectorTraining& options,
                              const std::string& name);

}  // namespace adhuc::localization
