#pragma once
// ARMI dataset directories, version 1 (../shared/formats/armi-dataset.md;
// docs/formats.md): read with validation, written atomically.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/files.hpp"
#include "adhuc/frame.hpp"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::armi {

inline constexpr const char* kFormat = "armi-dataset/1";

enum class Split { Train, Test };
const char* splitName(Split s) noexcept;

struct SequenceEntry {
  std::string id;
  std::optional<Split> split;  // absent: the evaluator splits 50/50 by instance
  // Who performs in it (optional): training's cross-validation keeps one
  // subject's sequences in one fold. Empty: not given.
  std::string subject;
  bool operator==(const SequenceEntry&) const = default;
};

struct DatasetIndex {
  std::vector<std::string> activities;  // class index = position
  std::vector<SequenceEntry> sequences;
  bool operator==(const DatasetIndex&) const = default;
};

// Inclusive frame range [start, end] of one activity by one person.
struct Segment {
  std::string activity;
  std::int64_t start = 0;
  std::int64_t end = 0;
  bool operator==(const Segment&) const = default;
};

struct PersonSegments {
  int id = 0;
  std::vector<Segment> segments;
  bool operator==(const PersonSegments&) const = default;
};

struct SequenceLabels {
  std::vector<PersonSegments> people;
  std::map<std::int64_t, std::vector<PersonTruth>> frames;  // frame -> people in view
  bool operator==(const SequenceLabels&) const = default;
};

// Readers. Every defect throws DataError naming the file and the field.
DatasetIndex readIndex(const std::filesystem::path& root);
CameraIntrinsics readCamera(const std::filesystem::path& cameraJson);
// `activities` checks segment labels; `frameCount` (if known) checks ranges.
SequenceLabels readLabels(const std::filesystem::path& labelsJson,
                          const std::vector<std::string>& activities,
                          std::optional<std::int64_t> frameCount = std::nullopt);

// One sequence as a FrameSource: frames are decoded lazily, in order.
class SequenceSource final : public FrameSource {
 public:
  // Reads camera.json and labels.json, lists the frames; throws DataError.
  SequenceSource(const std::filesystem::path& sequenceDir,
                 const std::vector<std::string>& activities);
  std::string name() const override { return dir_.string(); }
  const CameraIntrinsics& camera() const override { return camera_; }

 protected:
  std::optional<RgbdFrame> read() override;

 public:
  std::int64_t frameCount() const noexcept { return frameCount_; }
  bool hasColor() const noexcept { return hasColor_; }
  const SequenceLabels& labels() const noexcept { return labels_; }
  const SequenceLabels* activityLabels() const override { return &labels_; }
  // Decodes frame `index` (0 <= index < frameCount()).
  RgbdFrame frame(std::int64_t index) const;

 private:
  std::filesystem::path dir_;
  CameraIntrinsics camera_;
  SequenceLabels labels_;
  std::int64_t frameCount_ = 0;
  bool hasColor_ = false;
  std::int64_t cursor_ = 0;
};

struct DatasetSummary {
  std::size_t sequences = 0;
  std::int64_t frames = 0;
  std::size_t people = 0;  // distinct (sequence, person id)
  bool depthOnly = true;
  // instances per activity and split ("train", "test", "unsplit")
  std::map<std::string, std::map<std::string, std::size_t>> instances;
};

// Reads a whole dataset, every frame decoded; throws DataError on the first defect.
DatasetSummary check(const std::filesystem::path& root);

// Writes a dataset. Everything goes into a sibling temporary directory that
// replaces `root` only in commit(), so a failure (or a killed process) leaves
// whatever was at `root` untouched. Not committed: removed by the destructor.
class DatasetWriter {
 public:
  DatasetWriter(std::filesystem::path root, std::vector<std::string> activities);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Starts a sequence; frames then go in order from 0.
  void beginSequence(const std::string& id, std::optional<Split> split,
                     const CameraIntrinsics& camera, const std::string& subject = {});
  // Color may be empty only if every frame of the sequence has none.
  void writeFrame(const RgbdFrame& frame);
  void endSequence(const SequenceLabels& labels);
  // Writes dataset.json and moves the dataset into place.
  void commit();

  // PNG compression 0-9 (default 3: a fair trade of size against speed).
  void setPngCompression(int level) { pngCompression_ = level; }

 private:
  std::filesystem::path root_, staging_;
  DatasetIndex index_;
  std::optional<std::string> open_;
  CameraIntrinsics camera_;
  std::int64_t nextFrame_ = 0;
  std::optional<bool> color_;
  int pngCompression_ = 3;
  bool committed_ = false;
  std::unique_ptr<StagingGuard> stagingGuard_;  // removed on SIGINT/SIGTERM/SIGHUP
};

}  // namespace adhuc::armi
