#pragma once
// Person-activity instances as recognition sees them (ARMI: one (sequence,
// person, segment)). The engine finds and tracks people itself; an instance
// takes the features of the system track matched to its person (3D centres
// within 0.5 m, or boxes with IoU >= 0.5, for the majority of the segment's
// frames: ../shared/formats/armi-dataset.md). An instance whose person was
// never matched has no track and counts as wrong at test time.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/pipeline.hpp"
#include "adhuc/recognition/codebook.hpp"
#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc {
class Backend;
}

namespace adhuc::recognition {

struct Instance {
  std::string sequence;
  std::optional<armi::Split> split;
  int person = 0;
  std::string activity;
  std::int64_t start = 0, end = 0;  // inclusive frames
  int track = -1;                   // the matched system track; -1: never matched
  DescriptorMatrix descriptors{description::kDescriptorLength};  // the track's, in [start, end]
  std::vector<int> channels;  // each descriptor's histogram channel (Feature::channel)
  struct Place {
    std::int64_t frame = 0;  // Feature::frame
    int x = 0, y = 0;        // Feature::x, y
  };
  std::vector<Place> places;  // each descriptor's frame and pixel
  // Its cross-validation group (collect: SequenceOpener::group, else the
  // sequence): instances of one group are never in two folds.
  std::string group;
};

struct CollectionStats {
  std::int64_t frames = 0;
  double pipelineMs = 0;  // localization + tracking + features, summed
  std::int64_t features = 0;
};

// Runs a Pipeline(`parameters`) without a model (the front half and the
// features) over one source and returns its instances: every segment the
// run saw to its end. A run stopped at `maxFrames` leaves out the segments
// whose features would still come out (within the features' latency of the
// last frame read); at the end of the source, a segment ending in its last
// frames keeps the features its earlier frames have. `maxFrames` < 0: all.
// `onFrame` (if set) is called with each frame as it is read, before it is
// processed; what it throws stops the run. A source without activity labels
// (FrameSource::activityLabels) gives no instance.
std::vector<Instance> collectInstances(Backend& backend, FrameSource& source,
                                       const std::string& sequence,
                                       std::optional<armi::Split> split,
                                       const PipelineParameters& parameters,
                                       std::int64_t maxFrames, CollectionStats& stats,
                                       const std::function<void(const RgbdFrame&)>& onFrame = {});

}  // namespace adhuc::recognition
