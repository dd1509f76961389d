#pragma once
// Where frames come from: ARMI dataset directories, PCD sequences, UTD-MHAD
// (imported to ARMI), OpenNI2 and the simulator all yield RgbdFrames through
// this one interface.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "adhuc/frame.hpp"
#include "adhuc/image.hpp"

namespace adhuc {

namespace armi {
struct SequenceLabels;
}

// A defect in input data. what() names the file, the frame and the field:
// "s0001/labels.json: frames[3].people[0].box: expected 4 numbers, got 3".
class DataError : public Error {
 public:
  using Error::Error;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // For messages and reports: the path or the generator and its seed.
  virtual std::string name() const = 0;
  virtual const CameraIntrinsics& camera() const = 0;
  // The next frame, or nullopt at the end. Throws DataError on a defect.
  // Every frame is checked before it is handed out, whatever the source:
  // its index above the previous frame's (out of order or repeated frames
  // are refused), its timestamp finite and not before the previous one, its
  // depth (and color, if any) the camera's size. The DataError names the
  // source and the frame.
  std::optional<RgbdFrame> next();

  // What the source knows beyond its frames, for training and evaluation.
  // Each person's activity segments (ARMI datasets, the simulator), else null.
  virtual const armi::SequenceLabels* activityLabels() const { return nullptr; }
  // What each pixel of the last frame from next() shows (the simulator's
  // sim::ObjectLabel values, for scoring false reports by what they are),
  // else null.
  virtual const Image<std::int8_t>* pixelObjectLabels() const { return nullptr; }

 protected:
  // What a source implements: its next frame, or nullopt at the end.
  virtual std::optional<RgbdFrame> read() = 0;

 private:
  std::optional<std::int64_t> lastIndex_;
  double lastTimestampS_ = 0;
};

}  // namespace adhuc
