// OpenNI2 recordings and devices. The .oni layout written here is OpenNI2's
// own (its recorder, Source/Core/OniFileRecorder.cpp, and its player,
// Source/Drivers/OniFile/PlayerNode.cpp); docs/formats.md has the summary.
#include "adhuc/sources/openni2.hpp"

#include <OpenNI.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>

#include "oni_format.hpp"

namespace fs = std::filesystem;

namespace adhuc::openni2 {

namespace {

// ---- the .oni writer -----------------------------------------------------------

using namespace format;

constexpr int kNodeTypeDepth = 2, kNodeTypeImage = 3;
constexpr std::uint64_t kOniPixelDepth1mm = 100, kOniPixelRgb888 = 200;

// Little-endian, packed byte buffer.
struct PackedBytes {
  std::string b;
  template <class T>
  void put(T v) {
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // x86 and ARM Linux are little-endian
    b.append(raw, sizeof(T));
  }
  void str(const std::string& s) {  // u32 length with the NUL, then the bytes and NUL
    put(std::uint32_t(s.size() + 1));
    b.append(s);
    b.push_back('\0');
  }
};

// OpenNI's 16z coding of u16 values (Source/Drivers/OniFile/Formats/
// XnStreamCompression.cpp; checkOniRecording walks it): the first value
// little-endian, then each value as a 4-bit delta (last - value + 6, two to a
// byte; a byte's low nibble 0xD closes a lone one), or after 0xFF (0x?F when
// a nibble is pending) a delta byte (last - value + 192, for |delta| <= 63) or
// the value big-endian (it must be < 0x8000). Runs of zero deltas are not
// folded into 0xE? bytes (the recorder does; a reader takes both).
void encode16z(const std::vector<std::uint16_t>& v, std::string& out) {
  if (v.empty()) return;
  out.push_back(char(v[0] & 0xFF)), out.push_back(char(v[0] >> 8));
  int pending = -1;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const int d = int(v[i - 1]) - int(v[i]);
    if (d >= -6 && d <= 6) {
      if (pending < 0) {
        pending = d + 6;
      } else {
        out.push_back(char(pending << 4 | (d + 6)));
        pending = -1;
      }
      continue;
    }
    out.push_back(char(pending < 0 ? 0xFF : pending << 4 | 0x0F));
    pending = -1;
    if (d >= -63 && d <= 63) {
      out.push_back(char(d + 192));
    } else {
      out.push_back(char(v[i] >> 8)), out.push_back(char(v[i] & 0xFF));
    }
  }
  if (pending >= 0) out.push_back(char(pending << 4 | 0x0D));
}

// 16zT: a u16 count and the frame's distinct values in increasing order, then
// the 16z coding of each value's index among them.
void encode16zTable(const std::vector<std::uint16_t>& v, std::string& out) {
  std::vector<std::uint16_t> table(v);
  std::sort(table.begin(), table.end());
  table.erase(std::unique(table.begin(), table.end()), table.end());
  out.push_back(char(table.size() & 0xFF)), out.push_back(char(table.size() >> 8));
  for (const std::uint16_t t : table) out.push_back(char(t & 0xFF)), out.push_back(char(t >> 8));
  std::vector<std::uint16_t> index(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    index[i] = std::uint16_t(std::lower_bound(table.begin(), table.end(), v[i]) - table.begin());
  encode16z(index, out);
}

struct Stream {
  std::uint32_t node = 0;
  std::string name;
  int type = 0;
  std::uint32_t codec = kCodecUncompressed;
  std::uint64_t frameBytes = 0;
  std::uint64_t addedAt = 0;     // offset of NODE_ADDED (patched at close)
  std::uint64_t lastDataAt = 0;  // offset of the last NEW_DATA (undo chain)
  std::uint32_t frames = 0;
  std::uint64_t lastTimestamp = 0;
  struct Entry {
    std::uint64_t timestamp, pos;
  };
  std::vector<Entry> index;
};

}  // namespace

struct OniWriter::Impl {
  fs::path path, tmp;
  std::ofstream out;
  CameraIntrinsics camera;
  std::vector<Stream> streams;
  std::uint64_t pos = 0;
  bool closed = false;

  void emit(const PackedBytes& x) {
    out.write(x.b.data(), std::streamsize(x.b.size()));
    if (!out) throw Error(path.string() + ": write failed (disk full?); no file was replaced");
    pos += x.b.size();
  }
  // A record header: fieldsSize counts the 28 header bytes and the fields.
  static PackedBytes header(std::uint32_t type, std::uint32_t node, std::uint32_t fields,
                            std::uint32_t payload, std::uint64_t undo) {
    PackedBytes h;
    h.put(kRecordMagic), h.put(type), h.put(node), h.put(std::uint32_t(28 + fields)),
        h.put(payload), h.put(undo);
    return h;
  }
  PackedBytes nodeAdded(const Stream& s) const {
    PackedBytes f;
    f.str(s.name);
    f.put(std::int32_t(s.type)), f.put(s.codec), f.put(s.frames);
    f.put(std::uint64_t(0)), f.put(s.lastTimestamp),
        f.put(std::uint64_t(0));  // seek table patched below
    PackedBytes r = header(kNodeAdded, s.node, std::uint32_t(f.b.size()), 0, 0);
    r.b += f.b;
    return r;
  }
  void property(const Stream& s, std::uint32_t type, const std::string& name,
                const PackedBytes& data) {
    PackedBytes f;
    f.str(name);
    f.put(std::uint32_t(data.b.size()));
    f.b += data.b;
    PackedBytes r = header(type, s.node, std::uint32_t(f.b.size()), 0, 0);
    r.b += f.b;
    emit(r);
  }
  void intProperty(const Stream& s, const std::string& name, std::uint64_t v) {
    PackedBytes d;
    d.put(v);  // int properties are 8 bytes (the player reads a uint64)
    property(s, kIntProperty, name, d);
  }

  Impl(fs::path p, const CameraIntrinsics& cam, bool color, DepthCodec depthCodec)
      : path(std::move(p)), camera(cam) {
    cam.validate("oni writer: camera");
    tmp = path.string() + ".tmp-" + std::to_string(::getpid());
    out.open(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(tmp.string() + ": cannot create");
    PackedBytes h;  // the file header: "NI10", version 1.0.1.0, max timestamp, max node id
    h.b = "NI10";
    h.put(std::uint8_t(1)), h.put(std::uint8_t(0)), h.put(std::uint16_t(1)),
        h.put(std::uint32_t(0));
    h.put(std::uint64_t(~0ull)), h.put(std::uint32_t(color ? 2 : 1));
    emit(h);
    auto addStream = [&](std::uint32_t node, const char* name, int type,
                         std::uint64_t bytesPerPixel) {
      Stream s;
      s.node = node, s.name = name, s.type = type;
      s.frameBytes = std::uint64_t(cam.width) * std::uint64_t(cam.height) * bytesPerPixel;
      streams.push_back(s);
    };
    addStream(1, "Depth", kNodeTypeDepth, 2);
    streams[0].codec = depthCodec == DepthCodec::Z16        ? kCodec16z
                       : depthCodec == DepthCodec::Z16Table ? kCodec16zTable
                                                            : kCodecUncompressed;
    if (color) addStream(2, "Image", kNodeTypeImage, 3);
    const double hfov = 2 * std::atan(cam.width / (2 * cam.fx)),
                 vfov = 2 * std::atan(cam.height / (2 * cam.fy));
    for (auto& s : streams) {
      s.frames = ~0u, s.lastTimestamp = ~0ull;  // placeholders, as the recorder writes them
      s.addedAt = pos;
      emit(nodeAdded(s));
      s.frames = 0, s.lastTimestamp = 0;
      PackedBytes dev;
      char name[256] = "adhuc";
      dev.b.append(name, sizeof name);
      property(s, kGeneralProperty, "oniOriginalDevice", dev);
      intProperty(s, "oniRequiredFrameSize", s.frameBytes);
      intProperty(s, "xnIsGenerating", 1);
      if (s.type == kNodeTypeDepth) intProperty(s, "xnDeviceMaxDepth", 10000);
      PackedBytes mode;  // exactly 12 bytes: width, height, fps
      mode.put(std::uint32_t(cam.width)), mode.put(std::uint32_t(cam.height)),
          mode.put(std::uint32_t(std::lround(cam.fps)));
      intProperty(s, "xnSupportedMapOutputModesCount", 1);
      property(s, kGeneralProperty, "xnSupportedMapOutputModes", mode);
      property(s, kGeneralProperty, "xnMapOutputMode", mode);
      intProperty(s, "xnPixelFormat", s.type == kNodeTypeDepth ? 4 : 1);  // after the mode
      intProperty(s, "oniPixelFormat",
                  s.type == kNodeTypeDepth ? kOniPixelDepth1mm : kOniPixelRgb888);
      PackedBytes fov;
      fov.put(hfov), fov.put(vfov);
      property(s, kGeneralProperty, "xnFOV", fov);
      // Cropping (off): older players (Debian's 2.2.0.33) drop every frame
      // of a stream that has no cropping property.
      intProperty(s, "Cropping", 1);
      PackedBytes crop;  // exactly 12 bytes: int32 enabled, u16 x, y, width, height
      crop.put(std::int32_t(0)), crop.put(std::uint16_t(0)), crop.put(std::uint16_t(0)),
          crop.put(std::uint16_t(0)), crop.put(std::uint16_t(0));
      property(s, kGeneralProperty, "xnCropping", crop);
      intProperty(s, "Mirror", 1);
      intProperty(s, "xnMirror", 0);
    }
    for (auto& s : streams) {
      emit(header(kNodeStateReady, s.node, 0, 0, 0));
      PackedBytes db = header(kNodeDataBegin, s.node, 12, 0, 0);
      db.put(~0u), db.put(~0ull);
      emit(db);
    }
  }

  void frame(Stream& s, std::uint64_t timestampUs, const std::string& payload) {
    Stream::Entry e{timestampUs, pos};
    PackedBytes r = header(kNewData, s.node, 12, std::uint32_t(payload.size()), s.lastDataAt);
    r.put(timestampUs), r.put(std::uint32_t(s.frames + 1));  // frame ids count from 1
    s.lastDataAt = pos;
    emit(r);
    PackedBytes p;
    p.b = payload;
    emit(p);
    ++s.frames;
    s.lastTimestamp = timestampUs;
    s.index.push_back(e);
  }

  void finish() {
    std::vector<std::uint64_t> seekAt;
    for (auto& s : streams) {
      emit(header(kNodeRemoved, s.node, 0, 0, s.addedAt));
      seekAt.push_back(pos);
      PackedBytes t = header(kSeekTable, s.node, 0, std::uint32_t((s.frames + 1) * 20), 0);
      t.put(std::uint64_t(0)), t.put(std::uint32_t(0)), t.put(std::uint64_t(0));  // entry 0: unused
      for (const auto& e : s.index) t.put(e.timestamp), t.put(std::uint32_t(0)), t.put(e.pos);
      emit(t);
    }
    emit(header(kEnd, 0, 0, 0, 0));
    // Patch each NODE_ADDED with its frame count, last timestamp and seek table.
    for (std::size_t i = 0; i < streams.size(); ++i) {
      PackedBytes r = nodeAdded(streams[i]);
      std::memcpy(r.b.data() + r.b.size() - 8, &seekAt[i], 8);
      out.seekp(std::streamoff(streams[i].addedAt));
      out.write(r.b.data(), std::streamsize(r.b.size()));
    }
    out.flush();
    if (!out) throw Error(path.string() + ": write failed (disk full?); no file was replaced");
    out.close();
    if (!out)
      throw Error(path.string() + ": write failed on close (disk full?); no file was replaced");
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw Error(path.string() + ": cannot replace");
    closed = true;
  }
};

OniWriter::OniWriter(fs::path path, const CameraIntrinsics& camera, bool color,
                     DepthCodec depthCodec)
    : impl_(std::make_unique<Impl>(std::move(path), camera, color, depthCodec)) {}

OniWriter::~OniWriter() {
  if (impl_ && !impl_->closed) {
    impl_->out.close();
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
  }
}

void OniWriter::write(const RgbdFrame& f) {
  Impl& w = *impl_;
  if (w.closed) throw InvalidArgument(w.path.string() + ": written after close()");
  const CameraIntrinsics& c = w.camera;
  const std::string where = w.path.string() + ": frame " + std::to_string(w.streams[0].frames);
  if (f.depthM.width() != c.width || f.depthM.height() != c.height)
    throw InvalidArgument(where + ": depth is not " + std::to_string(c.width) + "x" +
                          std::to_string(c.height));
  const std::uint64_t ts = std::uint64_t(std::llround(double(w.streams[0].frames) * 1e6 / c.fps));
  const bool coded = w.streams[0].codec != kCodecUncompressed;
  std::vector<std::uint16_t> mm(f.depthM.pixelCount());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const double v = std::round(double(f.depthM.data()[i]) * 1000.0);
    mm[i] = std::isfinite(v) && v > 0 && v <= (coded ? 32767 : 65535) ? std::uint16_t(v) : 0;
  }
  std::string depth;
  if (w.streams[0].codec == kCodec16z) {
    encode16z(mm, depth);
  } else if (w.streams[0].codec == kCodec16zTable) {
    encode16zTable(mm, depth);
  } else {
    depth.resize(w.streams[0].frameBytes);
    std::memcpy(depth.data(), mm.data(), depth.size());  // little-endian u16
  }
  w.frame(w.streams[0], ts, depth);
  if (w.streams.size() > 1) {
    if (f.color.width() != c.width || f.color.height() != c.height)
      throw InvalidArgument(where + ": color is missing or not " + std::to_string(c.width) + "x" +
                            std::to_string(c.height));
    std::string rgb(w.streams[1].frameBytes, '\0');
    std::memcpy(rgb.data(), f.color.data(), rgb.size());  // Rgb8 is packed R, G, B
    w.frame(w.streams[1], ts, rgb);
  }
}

void OniWriter::close() {
  if (impl_->closed) return;
  impl_->finish();
}

// ---- playback and devices ------------------------------------------------------

namespace {

void initializeOpenNi() {
  static std::once_flag once;
  static openni::Status status = openni::STATUS_OK;
  // Initialized once and never shut down: OpenNI2 is process-wide, and
  // unloading its drivers at exit would hide what they still hold from the
  // leak checker's suppressions (tests/lsan.supp).
  std::call_once(once, [] { status = openni::OpenNI::initialize(); });
  if (status != openni::STATUS_OK)
    throw Error(std::string("OpenNI2 failed to initialize: ") + openni::OpenNI::getExtendedError());
}

}  // namespace

struct OpenNi2Source::Impl {
  std::string what;
  bool recording = false;
  openni::Device device;
  openni::VideoStream depth, color;
  bool hasColor = false;
  CameraIntrinsics camera;
  std::int64_t frames = -1, index = 0;

  [[noreturn]] void fail(const std::string& m) const {
    const std::string full = what + ": " + m + " (" + openni::OpenNI::getExtendedError() + ")";
    if (recording) throw DataError(full);
    throw Error(full);
  }

  explicit Impl(const std::string& source) : what(source) {
    initializeOpenNi();
    const char* uri = openni::ANY_DEVICE;
    std::string uriText;
    if (source == "device") {
    } else if (source.starts_with("device:")) {
      uriText = source.substr(7);
      uri = uriText.c_str();
    } else {
      recording = true;
      std::error_code ec;
      if (!fs::is_regular_file(source, ec)) throw DataError(source + ": missing");
      checkOniRecording(source);  // the player trusts the file: it is held to its layout first
      uri = source.c_str();
    }
    if (device.open(uri) != openni::STATUS_OK)
      fail(recording ? "OpenNI2 cannot play this file (not an OpenNI2 recording, or truncated)"
                     : "no OpenNI2 device could be opened");
    if (!device.hasSensor(openni::SENSOR_DEPTH)) fail("has no depth stream");
    if (depth.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK)
      fail("cannot create the depth stream");
    hasColor = device.hasSensor(openni::SENSOR_COLOR) &&
               color.create(device, openni::SENSOR_COLOR) == openni::STATUS_OK;
    if (recording) {
      openni::PlaybackControl* pc = device.getPlaybackControl();
      if (!pc) fail("no playback control");
      pc->setRepeatEnabled(false);
      // Real-time pacing. The player has no back-pressure (at full speed it
      // overwrites frames nobody has read yet) and its manual mode advances
      // only on seeks, so frames are read at their own rate and any frame
      // missed is fetched again by seeking to it (readStreamFrame).
      pc->setSpeed(1.0f);
      frames = pc->getNumberOfFrames(depth);
    } else {
      openni::VideoMode m = depth.getVideoMode();
      m.setResolution(640, 480), m.setFps(30), m.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
      depth.setVideoMode(m);
      if (hasColor &&
          device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
        device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
    const openni::VideoMode m = depth.getVideoMode();
    if (m.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM &&
        m.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_100_UM)
      fail("depth pixel format " + std::to_string(int(m.getPixelFormat())) +
           " is not DEPTH_1_MM or DEPTH_100_UM");
    camera.width = m.getResolutionX();
    camera.height = m.getResolutionY();
    camera.fps = m.getFps() > 0 ? m.getFps() : 30.0;
    // OpenNI2 gives fields of view, not focal lengths; the principal point is the centre.
    camera.fx = camera.width / (2.0 * std::tan(double(depth.getHorizontalFieldOfView()) / 2.0));
    camera.fy = camera.height / (2.0 * std::tan(double(depth.getVerticalFieldOfView()) / 2.0));
    camera.cx = (camera.width - 1) / 2.0;
    camera.cy = (camera.height - 1) / 2.0;
    camera.depthScale = m.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_1_MM ? 0.001 : 0.0001;
    if (!(camera.fx > 0) || !std::isfinite(camera.fx)) camera.fx = camera.fy = 525.0;
    if (hasColor) {
      const openni::VideoMode cm = color.getVideoMode();
      if (cm.getPixelFormat() != openni::PIXEL_FORMAT_RGB888 ||
          cm.getResolutionX() != camera.width || cm.getResolutionY() != camera.height)
        fail("color stream is not RGB888 at the depth's size");
    }
    if (depth.start() != openni::STATUS_OK) fail("cannot start the depth stream");
    if (hasColor && color.start() != openni::STATUS_OK) fail("cannot start the color stream");
  }

  ~Impl() {
    depth.stop(), color.stop();
    depth.destroy(), color.destroy();
    device.close();
  }

  // The next frame of `stream`; for a recording, exactly frame `index` + 1
  // (OpenNI frame ids count from 1), seeking back to it if it was missed.
  void readStreamFrame(openni::VideoStream& stream, openni::VideoFrameRef& out, const char* what) {
    const int want = int(index) + 1;
    for (int attempt = 0; attempt < 8; ++attempt) {
      openni::VideoStream* streams[] = {&stream};
      int ready = -1;
      if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, 5000) != openni::STATUS_OK)
        fail("frame " + std::to_string(index) + ": no " + what + " frame within 5 s");
      if (stream.readFrame(&out) != openni::STATUS_OK || !out.isValid())
        fail("frame " + std::to_string(index) + ": cannot read the " + what + " frame");
      if (!recording || out.getFrameIndex() == want) return;
      if (device.getPlaybackControl()->seek(stream, want) != openni::STATUS_OK)
        fail("frame " + std::to_string(index) + ": cannot seek to the " + what + " frame");
    }
    fail("frame " + std::to_string(index) + ": the " + what + " frame kept arriving out of order");
  }

  std::optional<RgbdFrame> next() {
    if (recording && index >= frames) return std::nullopt;
    openni::VideoFrameRef d, c;
    readStreamFrame(depth, d, "depth");
    if (d.getWidth() != camera.width || d.getHeight() != camera.height)
      fail("frame " + std::to_string(index) + ": depth frame size changed");
    RgbdFrame f;
    f.index = index;
    f.timestampS = double(d.getTimestamp()) * 1e-6;
    f.camera = camera;
    f.depthM = Image<float>(camera.width, camera.height);
    const auto* row0 = static_cast<const std::uint8_t*>(d.getData());
    for (int y = 0; y < camera.height; ++y) {
      const auto* row =
          reinterpret_cast<const openni::DepthPixel*>(row0 + std::size_t(y) * d.getStrideInBytes());
      for (int x = 0; x < camera.width; ++x)
        f.depthM.at(x, y) = float(double(row[x]) * camera.depthScale);
    }
    if (hasColor) {
      readStreamFrame(color, c, "color");
      f.color = Image<Rgb8>(camera.width, camera.height);
      const auto* c0 = static_cast<const std::uint8_t*>(c.getData());
      for (int y = 0; y < camera.height; ++y)
        std::memcpy(&f.color.at(0, y), c0 + std::size_t(y) * c.getStrideInBytes(),
                    std::size_t(camera.width) * 3);
    }
    ++index;
    return f;
  }
};

OpenNi2Source::OpenNi2Source(const std::string& source) : impl_(std::make_unique<Impl>(source)) {}
OpenNi2Source::~OpenNi2Source() = default;
std::string OpenNi2Source::name() const { return impl_->what; }
const CameraIntrinsics& OpenNi2Source::camera() const { return impl_->camera; }
std::optional<RgbdFrame> OpenNi2Source::read() { return impl_->next(); }
std::int64_t OpenNi2Source::frameCount() const { return impl_->frames; }

}  // namespace adhuc::openni2
