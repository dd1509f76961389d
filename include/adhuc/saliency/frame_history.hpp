#pragma once
// The last few frames as the saliency and descriptor kernels read them: one
// ring shared by every person (the temporal Gabor of eq. (4) and the HOG3D
// support of eq. (11) both reach back in time). Each frame is turned once
// into integer channel samples (kernel_abi.h: 8-bit luma, depth in cm) and
// keeps its depth in metres for the pass-through tests.
#include <cstdint>
#include <deque>

#include "adhuc/frame.hpp"
#include "adhuc/image.hpp"

namespace adhuc::saliency {

struct ChannelFrame {
  std::int64_t index = 0;
  Image<std::uint16_t> intensity;  // luma 0-255; empty for a depth-only source
  Image<std::uint16_t> depthCm;    // centimetres, 0 = no reading, <= ADHUC_MAX_SAMPLE
  Image<float> depthM;             // metres; 0, NaN, inf = no reading

  int width() const noexcept { return depthM.width(); }
  int height() const noexcept { return depthM.height(); }
  bool hasColor() const noexcept { return !intensity.empty(); }
};

// Luma (Rec. 601 weights in Q8, (77 R + 150 G + 29 B + 128) >> 8) and depth
// in whole centimetres (rounded, clamped to ADHUC_MAX_SAMPLE = 10.23 m, past
// the Kinect's 8 m range). Throws DataError if color and depth sizes differ.
ChannelFrame makeChannelFrame(const RgbdFrame& frame);

// Throws InvalidArgument unless `channels` are of `frame` (its index, size
// and channel set): for stages that take channels made beforehand.
void checkChannelsOf(const ChannelFrame& channels, const RgbdFrame& frame);

class FrameHistory {
 public:
  // Holds the newest `capacity` frames (>= 1).
  explicit FrameHistory(int capacity);

  // Appends a frame. A frame that does not follow the newest one (a source
  // that skipped or restarted), or has another size or channel set, starts
  // the history anew: the filters never mix frames that are not consecutive.
  void push(ChannelFrame frame);

  int capacity() const noexcept { return capacity_; }
  bool empty() const noexcept { return frames_.empty(); }
  std::int64_t oldest() const;  // index of the oldest frame held; throws if empty
  std::int64_t newest() const;
  bool holds(std::int64_t index) const noexcept;
  bool holds(std::int64_t first, std::int64_t last) const noexcept;  // [first, last]
  // Throws InvalidArgument naming the index and what is held.
  const ChannelFrame& at(std::int64_t index) const;

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  bool hasColor() const noexcept { return hasColor_; }
  // Unique per history and per restart: device-side copies key on it.
  std::uint64_t generation() const noexcept { return generation_; }

 private:
  int capacity_;
  std::deque<ChannelFrame> frames_;
  int width_ = 0, height_ = 0;
  bool hasColor_ = false;
  std::uint64_t generation_ = 0;
};

}  // namespace adhuc::saliency
