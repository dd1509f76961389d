#pragma once
// A source of one given frame, for tests that hand a trainer or a pipeline a
// constructed frame; `label` is its name in messages.
#include <optional>
#include <string>
#include <utility>

#include "adhuc/sources/frame_source.hpp"

struct OneFrameSource final : adhuc::FrameSource {
  adhuc::RgbdFrame f;
  std::string label = "one-frame";
  bool done = false;
  OneFrameSource() = default;
  OneFrameSource(adhuc::RgbdFrame frame, std::string name)
      : f(std::move(frame)), label(std::move(name)) {}
  std::string name() const override { return label; }
  const adhuc::CameraIntrinsics& camera() const override { return f.camera; }

 protected:
  std::optional<adhuc::RgbdFrame> read() override {
    if (done) return std::nullopt;
    done = true;
    return f;
  }
};
