#pragma once
// One way to name an input on the command line or in a program:
//   sim:PRESET[:SEED[-LAST]]  simulated scenes (presets easy, paper, hard)
//   sim:benchmark             the project's ARMI benchmark scenes (docs/benchmark.md)
//   sim:benchmark-large       three times as many, the benchmark's first
//   DIR with dataset.json     every sequence of an ARMI dataset
//   FILE.pcd                  one organized point cloud (one frame)
//   DIR of *.pcd              a PCD sequence
//   DIR of frame_*_depth.*    a PCL grabber recording (TIFF or PCLZF)
//   FILE.oni, or openni2[:URI] an OpenNI2 recording or device
//   bag:FILE.bag[:depth=T][:color=T|none][:camera_info=T][:sync_ms=MS]
//                             a ROS 1 bag (include/adhuc/sources/rosbag.hpp)
//   depth-only:SPEC           any of these without its color
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/sources/armi_dataset.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc {

struct SequenceOpener {
  std::string name;
  std::optional<armi::Split> split;                    // where the input says
  std::optional<std::int64_t> frames;                  // where known before opening
  std::function<std::unique_ptr<FrameSource>()> open;  // opened when needed
  // What the sequence is made of, cheaply and without reading its frames,
  // for caches of what was computed from it (recognition/feature_cache.hpp):
  // a simulated scene's preset and seed; for files and folders the names
  // (relative to the input), sizes and modification times of the files.
  // Empty: no identity (a live sensor).
  std::string identity;
  // Who or what the sequence shares with others, so that cross-validation
  // keeps them in one fold (a dataset's `subject`, docs/formats.md); empty:
  // the sequence stands alone.
  std::string group;
};

// The sequences `spec` names, optionally only those of one split (inputs
// that have no split, such as sim:PRESET:SEEDS, are always kept: the user
// named them).
// InvalidArgument for a spec that names nothing; DataError for a bad input.
std::vector<SequenceOpener> openSequences(const std::string& spec,
                                          std::optional<armi::Split> only = std::nullopt);

// Whether `spec` names a live sensor (openni2[:URI]): one that streams at its
// own rate and does not wait for the engine (FrameFeed::WhenFull::DropQueued).
bool isLiveSource(const std::string& spec);

}  // namespace adhuc
