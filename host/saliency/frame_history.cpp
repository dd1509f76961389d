#include "adhuc/saliency/frame_history.hpp"

#include <algorithm>
#include <atomic>
#include <cfloat>

#include "adhuc/kernel_abi.h"
#include "adhuc/sources/frame_source.hpp"

namespace adhuc::saliency {

namespace {
std::uint64_t nextGeneration() {
  static std::atomic<std::uint64_t> counter{1};
  return counter.fetch_add(1);
}

// The depth channel, eq. (1)'s depth sample: centimetres rounded half up
// (as lround), capped at ADHUC_MAX_SAMPLE, 0 where there is no reading
// (zero, negative, infinite or NaN depth). Branch-free so that it
// vectorizes (about half the time of the branching loop it replaced,
// docs/experiments/2026-12-22-back-half-speed.md): x = z * 100 is exact in
// double (24 + 7 bits), and so is x + 0.5 wherever it can reach an integer,
// so truncating min(x + 0.5, cap) is lround's answer below the cap and the
// cap above it. Checked against min(cap, lround(z * 100)) for every one of
// the 2^32 float bit patterns (ChannelFrameLong.DepthInCentimetresIsLround-
// ForEveryFloat, tests/test_features.cpp).
void centimetresOf(const float* depthM, std::uint16_t* cm, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const float z = depthM[i];
    const double x = std::min(double(z) * 100.0 + 0.5, double(ADHUC_MAX_SAMPLE));
    cm[i] = z > 0.0f && z <= FLT_MAX ? std::uint16_t(int(x)) : std::uint16_t(0);
  }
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
  centimetresOf(c.depthM.data(), c.depthCm.data(), c.depthM.pixelCount());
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

void checkChannelsOf(const ChannelFrame& channels, const RgbdFrame& frame) {
  auto shape = [](std::int64_t index, int w, int h, bool color) {
    return std::to_string(index) + " (" + std::to_string(w) + "x" + std::to_string(h) +
           (color ? ", color)" : ", depth only)");
  };
  if (channels.index != frame.index || channels.width() != frame.depthM.width() ||
      channels.height() != frame.depthM.height() || channels.hasColor() != frame.hasColor())
    throw InvalidArgument(
        "features: the channels given are of frame " +
        shape(channels.index, channels.width(), channels.height(), channels.hasColor()) +
        ", not of frame " +
        shape(frame.index, frame.depthM.width(), frame.depthM.height(), frame.hasColor()));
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
