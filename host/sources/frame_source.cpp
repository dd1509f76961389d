#include "adhuc/sources/frame_source.hpp"

#include <string>

namespace adhuc {

std::optional<RgbdFrame> FrameSource::next() {
  std::optional<RgbdFrame> f = read();
  if (!f) return f;
  // Built only for a message: name() can be a path, and this runs every frame.
  const auto where = [&] { return name() + ": frame " + std::to_string(f->index); };
  if (lastIndex_ && f->index <= *lastIndex_)
    throw DataError(where() + " arrived after frame " + std::to_string(*lastIndex_) +
                    " (frames out of order or repeated)");
  if (!std::isfinite(f->timestampS))
    throw DataError(where() + ": timestamp is not a finite number");
  if (lastIndex_ && f->timestampS < lastTimestampS_)
    throw DataError(where() + ": timestamp " + std::to_string(f->timestampS) +
                    " s is before the previous frame's " + std::to_string(lastTimestampS_) + " s");
  const CameraIntrinsics& c = camera();
  auto size = [](int w, int h) { return std::to_string(w) + "x" + std::to_string(h); };
  if (f->depthM.width() != c.width || f->depthM.height() != c.height)
    throw DataError(where() + ": depth is " + size(f->depthM.width(), f->depthM.height()) +
                    ", the camera is " + size(c.width, c.height));
  if (f->hasColor() && (f->color.width() != c.width || f->color.height() != c.height))
    throw DataError(where() + ": color is " + size(f->color.width(), f->color.height()) +
                    ", the camera is " + size(c.width, c.height));
  lastIndex_ = f->index;
  lastTimestampS_ = f->timestampS;
  return f;
}

}  // namespace adhuc
