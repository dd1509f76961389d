#include "adhuc/saliency/frame_history.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "adhuc/kernel_abi.h"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::saliency {

namespace {
std::uint64_t nextGeneration() {
  static std::atomic<std::uint64_t> counter{1};
  return counter.fetch_add(1);
}

// min(ADHUC_MAX_SAMPLE, lround(x)) for 0 < x < 2^63, without libm's call
// per pixel (a frame has 307,200): below the cap, x - trunc(x) is exact in
// double, and lround rounds halves away from zero, i.e. up. From 2^63 on
// (depths past 9.2e16 m) lround overflowed and the channel read 0; it reads
// the cap.
std::uint16_t centimetresOf(double x) {
  if (!(x < double(ADHUC_MAX_SAMPLE))) return ADHUC_MAX_SAMPLE;
  const long t = long(x);
  return std::uint16_t(t + (x - double(t) >= 0.5));
}
}  // namespace

ChannelFrame makeChannelFrame(const RgbdFrame& frame) {
  const int w = frame.depthM.width(), h = frame.depthM.height();
  if (frame.hasColor() && (frame.color.width() != w || frame.color.height() != h))
    throw DataError("frame " + std::to_string(frame.index) + ": color is " +
                    std::to_string(frame.color.width()) + "x" +
                    std::to_string(frame.color.height()) + " but depth is " + std::to_string(w) +
                    "x" + std::to_string(h));
  ChannelFrame c;
  c.index = frame.index;
  c.depthM = frame.depthM;
  c.depthCm = Image<std::uint16_t>(w, h);
  for (std::size_t i = 0; i < c.depthM.pixelCount(); ++i) {
    const float z = c.depthM.data()[i];
    if (std::isfinite(z) && z > 0.0f) c.depthCm.data()[i] = centimetresOf(double(z) * 100.0);
  }
  if (frame.hasColor()) {
    c.intensity = Image<std::uint16_t>(w, h);
    const Rgb8* rgb = frame.color.data();
    std::uint16_t* luma = c.intensity.data();
    for (std::size_t i = 0; i < c.intensity.pixelCount(); ++i) {
      const Rgb8& p = rgb[i];  // read in place (a copy of the 3-byte pixel went through the stack)
      luma[i] = std::uint16_t((77 * p.r + 150 * p.g + 29 * p.b + 128) >> 8);
    }
  }
  return c;
}

FrameHistory::FrameHistory(int capacity) : capacity_(capacity), generation_(nextGeneration()) {
  if (capacity < 1)
    throw InvalidArgument("FrameHistory: capacity must be >= 1, got " + std::to_string(capacity));
}

void FrameHistory::push(ChannelFrame frame) {
  const bool follows = !frames_.empty() && frame.index == frames_.back().index + 1 &&
                       frame.width() == width_ && frame.height() == height_ &&
                       frame.hasColor() == hasColor_;
  if (!follows) {
    frames_.clear();
    width_ = frame.width();
    height_ = frame.height();
    hasColor_ = frame.hasColor();
    generation_ = nextGeneration();
  }
  frames_.push_back(std::move(frame));
  while (int(frames_.size()) > capacity_) frames_.pop_front();
}

std::int64_t FrameHistory::oldest() const {
  if (frames_.empty()) throw InvalidArgument("FrameHistory: empty");
  return frames_.front().index;
}

std::int64_t FrameHistory::newest() const {
  if (frames_.empty()) throw InvalidArgument("FrameHistory: empty");
  return frames_.back().index;
}

bool FrameHistory::holds(std::int64_t index) const noexcept {
  return !frames_.empty() && index >= frames_.front().index && index <= frames_.back().index;
}

bool FrameHistory::holds(std::int64_t first, std::int64_t last) const noexcept {
  return first <= last && holds(first) && holds(last);
}

const ChannelFrame& FrameHistory::at(std::int64_t index) const {
  if (!holds(index))
    throw InvalidArgument(
        "FrameHistory: frame " + std::to_string(index) + " is not held (" +
        (frames_.empty() ? std::string("empty")
                         : "frames " + std::to_string(oldest()) + "-" + std::to_string(newest())) +
        ")");
  return frames_[std::size_t(index - frames_.front().index)];
}

}  // namespace adhuc::saliency
