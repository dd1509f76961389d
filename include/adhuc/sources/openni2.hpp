#pragma once
// OpenNI2: live devices and .oni recordings through OpenNI2's own playback,
// and a writer of .oni recordings (OpenNI2's file format, docs/formats.md), so
// that the playback path can be proven without a sensor.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "adhuc/sources/frame_source.hpp"

namespace adhuc::openni2 {

// How the depth stream's frames are stored: OpenNI's uncompressed codec
// ("NONE"), its 16z delta coding ("16zP"), or 16z over indices into a table of
// the frame's distinct depths ("16zT", what OpenNI2's recorder writes for
// depth by default).
enum class DepthCodec { None, Z16, Z16Table };

// Writes RGB-D frames as an OpenNI2 recording: file format 1.0.1.0, a depth
// stream (DEPTH_1_MM, `depthCodec`) and, if `color`, an image stream (RGB888,
// uncompressed). Depth is stored in millimetres (metres x 1000, rounded; out
// of range or invalid: 0; 16z codes depths up to 32767 mm, deeper ones are 0).
// The field of view is written from fx and fy. Everything goes to a temporary
// file that close() renames into place; a writer destroyed without close()
// leaves no file and replaces none.
class OniWriter {
 public:
  OniWriter(std::filesystem::path path, const CameraIntrinsics& camera, bool color,
            DepthCodec depthCodec = DepthCodec::None);
  ~OniWriter();
  OniWriter(const OniWriter&) = delete;
  OniWriter& operator=(const OniWriter&) = delete;

  void write(const RgbdFrame& frame);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A stream of a recording, as checkOniRecording found it.
struct OniStreamLayout {
  std::uint32_t node = 0;
  int type = 0;       // 2 depth, 3 image, 5 IR
  std::string name;   // "Depth", "Image", ...
  std::string codec;  // "NONE", "16zP", "16zT", "Im8z", "JPEG"
  int width = 0, height = 0;
  std::uint64_t frameBytes = 0;  // decoded (0 for JPEG streams)
  std::uint32_t frames = 0;
  // OniPixelFormat (100 DEPTH_1_MM, 101 DEPTH_100_UM, 200 RGB888, ...; an
  // older file's xnPixelFormat mapped to it), -1 if none.
  std::int64_t pixelFormat = -1;
  int fps = 0;                          // xnMapOutputMode's
  double hfovRad = 0.0, vfovRad = 0.0;  // xnFOV (0: none)
  struct Frame {                        // a NEW_DATA record
    std::uint64_t payloadAt = 0;
    std::uint32_t payloadSize = 0;
    std::uint64_t timestampUs = 0;
    int width = 0, height = 0;  // the stream's mode when it was written
  };
  std::vector<Frame> records;  // in frame-id order
};

// Walks every record of an .oni recording and holds it to the layout
// OpenNI2's player reads (docs/formats.md), which trusts the file: each
// record's fields exactly their declared size, names bounded and
// NUL-terminated, property sizes exact where the player reads a fixed size,
// node ids inside the header's table (at most 64), undo positions pointing at
// earlier records, frames only for ready streams of a known codec, every frame
// decoding to exactly its stream's size (NONE by its size; 16z, 16zT, 8z and
// JPEG streams walked token by token), seek tables pointing at their frames,
// and an END. Throws DataError naming the file, the record's byte offset and
// the field. OpenNi2Source runs it before the player sees a file.
// `frames`: Walked checks every compressed frame's payload too (what
// OpenNI2's player needs: it decodes whatever it finds); WhenRead leaves
// them to the reader, which checks each frame as it decodes it (a damaged
// frame is then an error when it is read; uncompressed frames are always
// checked, by their size).
enum class OniFrames { Walked, WhenRead };
std::vector<OniStreamLayout> checkOniRecording(const std::filesystem::path& file,
                                               OniFrames frames = OniFrames::Walked);
// The same over bytes in memory (`where` names them in errors).
std::vector<OniStreamLayout> checkOniRecording(std::string_view bytes, const std::string& where);
// One frame's payload held to its stream (codec, size): what
// checkOniRecording does for every NEW_DATA record. Throws DataError.
void checkOniFrame(const OniStreamLayout& stream, std::string_view payload,
                   const std::string& where);

// One frame decoded: NONE as it is, 16z / 16zT to little-endian u16 values,
// 8z to its bytes, JPEG to R, G, B (OpenCV's decoder, after the check's walk).
// Throws DataError for a frame checkOniFrame refuses.
std::vector<std::uint8_t> decodeOniFrame(const OniStreamLayout& stream, std::string_view payload,
                                         const std::string& where);

// .oni recordings read by this engine rather than OpenNI2's player: the file
// is checked (checkOniRecording), then each frame is read from its record
// and decoded here (depth NONE, 16z or 16zT; color NONE, 8z or JPEG) when it
// is asked for, as fast as it is asked for: no real-time pacing and no
// seeking in a playing player (OpenNI2's crashes on it, docs/formats.md).
// The frames are those OpenNi2Source gives for the same file (the tests hold
// them equal): depth DEPTH_1_MM or DEPTH_100_UM, color RGB888 at the depth's
// size (else no color is read), intrinsics from the fields of view, frame i
// being each stream's frame id i + 1. What `adhuc` opens .oni files with.
class OniFileSource final : public FrameSource {
 public:
  explicit OniFileSource(const std::filesystem::path& file);
  ~OniFileSource() override;
  std::string name() const override;
  const CameraIntrinsics& camera() const override;
  std::int64_t frameCount() const;

 protected:
  std::optional<RgbdFrame> read() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Frames from OpenNI2: `source` is an .oni file, or "device" (the first
// device) or "device:URI". Recordings play with repeat off, one frame per
// next(); live devices stream at 640x480 30 Hz with depth registered to color
// where the device supports it. A file is checked first (checkOniRecording).
// Throws DataError (file) or Error (device) with OpenNI2's own message.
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
