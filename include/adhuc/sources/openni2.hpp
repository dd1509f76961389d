#pragma once
// OpenNI2: live devices and .oni recordings through OpenNI2's own playback,
// and a writer of .oni recordings (OpenNI2's file format, docs/formats.md), so
// that the playback path can be proven without a sensor.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/sources/frame_source.hpp"

namespace adhuc::openni2 {

// Writes RGB-D frames as an OpenNI2 recording: file format 1.0.1.0, a depth
// stream (DEPTH_1_MM) and, if `color`, an image stream (RGB888), both with
// OpenNI's uncompressed codec. Depth is stored in millimetres (metres x 1000,
// rounded; out of range or invalid: 0). The field of view is written from
// fx and fy. Everything goes to a temporary file that close() renames into
// place; a writer destroyed without close() leaves no file and replaces none.
class OniWriter {
 public:
  OniWriter(std::filesystem::path path, const CameraIntrinsics& camera, bool color);
  ~OniWriter();
  OniWriter(const OniWriter&) = delete;
  OniWriter& operator=(const OniWriter&) = delete;

  void write(const RgbdFrame& frame);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Frames from OpenNI2: `source` is an .oni file, or "device" (the first
// device) or "device:URI". Recordings play with repeat off, one frame per
// next(); live devices stream at 640x480 30 Hz with depth registered to color
// where the device supports it. Throws DataError (file) or Error (device)
// with OpenNI2's own message.
class OpenNi2Source final : public FrameSource {
 public:
  explicit OpenNi2Source(const std::string& source);
  ~OpenNi2Source() override;
  std::string name() const override;
  const CameraIntrinsics& camera() const override;

 protected:
  std::optional<RgbdFrame> read() override;

 public:
  // Frames in a recording (-1 for a live device).
  std::int64_t frameCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adhuc::openni2
