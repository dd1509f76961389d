// The .oni structure check: every record of a recording walked and held to
// the layout OpenNI2's player (Source/Drivers/OniFile: PlayerNode.cpp,
// DataRecords.h, Formats/XnStreamCompression.cpp) reads, before the player
// sees the file. The player trusts the file: it reads a record's fields into a
// fixed 5.76 MB buffer by their declared size, allocates property data and the
// node table by sizes it does not bound, follows undo and seek positions
// without checks, calls a codec it may not have, and its 16z, 16zT and 8z
// decoders write past their output on streams that do not fit the frame. So
// each of those is checked here, exactly; what fails is a DataError naming the
// file, the record's offset and the field. docs/formats.md has the rules.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "adhuc/error.hpp"
#include "adhuc/sources/openni2.hpp"
#include "oni_format.hpp"

namespace fs = std::filesystem;

namespace adhuc::openni2 {

namespace {

using namespace format;

// The player's buffers (PlayerNode.cpp): one frame of at most 1600 x 1200 x 3
// bytes, one record of at most that and its fields.
constexpr std::uint64_t kDataMaxSize = 1600ull * 1200 * 3;
constexpr std::uint64_t kRecordMaxSize = kDataMaxSize + 121;
constexpr std::uint32_t kMaxNameLength = 80;  // XN_MAX_NAME_LENGTH, with the NUL
constexpr std::uint32_t kMaxNodes = 64;       // far above any recorder's
constexpr std::uint32_t kMaxPropertyBytes = std::uint32_t(kDataMaxSize);

// Random access to the file's bytes (a recording can be gigabytes: only
// headers, fields and what a check must see are read).
class Bytes {
 public:
  virtual ~Bytes() = default;
  virtual std::uint64_t size() const = 0;
  virtual void read(std::uint64_t at, void* out, std::size_t n) = 0;
};

class MemoryBytes final : public Bytes {
 public:
  explicit MemoryBytes(std::string_view b) : b_(b) {}
  std::uint64_t size() const override { return b_.size(); }
  void read(std::uint64_t at, void* out, std::size_t n) override {
    std::memcpy(out, b_.data() + at, n);
  }

 private:
  std::string_view b_;
};

class FileBytes final : public Bytes {
 public:
  FileBytes(const fs::path& file) : in_(file, std::ios::binary) {
    std::error_code ec;
    size_ = fs::file_size(file, ec);
    if (ec || !in_) throw DataError(file.string() + ": cannot be read");
    where_ = file.string();
  }
  std::uint64_t size() const override { return size_; }
  void read(std::uint64_t at, void* out, std::size_t n) override {
    in_.seekg(std::streamoff(at));
    in_.read(static_cast<char*>(out), std::streamsize(n));
    if (!in_) throw DataError(where_ + ": read failed at byte " + std::to_string(at));
  }

 private:
  std::ifstream in_;
  std::uint64_t size_ = 0;
  std::string where_;
};

// Little-endian fields of one record, read in order; running past the end is
// an error naming the record and the field.
class Fields {
 public:
  Fields(std::string data, std::string where) : d_(std::move(data)), where_(std::move(where)) {}
  template <class T>
  T get(const char* field) {
    if (d_.size() - at_ < sizeof(T)) fail(std::string(field) + " is cut short");
    T v;
    std::memcpy(&v, d_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  // A u32 length (with the NUL), then the bytes; at most the player's names.
  std::string string(const char* field) {
    const auto n = get<std::uint32_t>(field);
    if (n < 1 || n > kMaxNameLength)
      fail(std::string(field) + ": a name of " + std::to_string(n) + " bytes (1 to " +
           std::to_string(kMaxNameLength) + " with its NUL)");
    if (d_.size() - at_ < n) fail(std::string(field) + " is cut short");
    if (d_[at_ + n - 1] != '\0') fail(std::string(field) + " does not end in a NUL");
    std::string s = d_.substr(at_, n - 1);
    if (s.find('\0') != std::string::npos) fail(std::string(field) + " holds a NUL");
    at_ += n;
    return s;
  }
  std::string bytes(std::size_t n, const char* field) {
    if (d_.size() - at_ < n) fail(std::string(field) + " is cut short");
    std::string s = d_.substr(at_, n);
    at_ += n;
    return s;
  }
  // The fields must have exactly the size the header gave them.
  void end(const char* record) {
    if (at_ != d_.size())
      fail(std::string(record) + ": " + std::to_string(d_.size() - at_) + " bytes past its fields");
  }
  [[noreturn]] void fail(const std::string& m) const { throw DataError(where_ + ": " + m); }

 private:
  std::string d_;
  std::size_t at_ = 0;
  std::string where_;
};

struct Node {
  std::uint32_t id = 0;
  std::string name;
  int type = 0;
  std::uint32_t codec = 0;
  std::uint32_t frames = 0;       // NODE_ADDED's count
  std::uint64_t seekTableAt = 0;  // 0: none (older records)
  bool ready = false, removed = false;
  int width = 0, height = 0;
  bool cropping = false;
  std::int64_t oniPixelFormat = -1, xnPixelFormat = -1, requiredFrameSize = -1;
  std::uint32_t newData = 0;                                // NEW_DATA records seen
  std::map<std::uint32_t, std::uint64_t> frameAt;           // frame id -> NEW_DATA offset
  std::map<std::uint32_t, OniStreamLayout::Frame> records;  // frame id -> its payload
  std::uint64_t addedAt = 0, lastDataAt = 0;
  std::uint32_t lastFrameId = 0;
  std::map<std::string, std::uint64_t> propertyAt;  // name -> its last record's offset
  int fps = 0;
  double hfov = 0, vfov = 0;
  std::set<std::uint64_t> seekTables;  // offsets of its checked SEEK_TABLEs
};

bool isGenerator(int type) { return type == 2 || type == 3 || type == 5; }  // depth, image, IR

// Bytes per pixel of a stream's pixel format (OniEnums.h; older files' xn
// formats: 1 RGB24, 2 YUV422, 3 GRAY8, 4 GRAY16); 0 for formats this engine
// cannot size (JPEG).
int bytesPerPixel(const Node& n) {
  switch (n.oniPixelFormat) {
    case 100:
    case 101:
    case 102:
    case 103:
      return 2;  // depth 1 mm, 100 um, shift 9.2, 9.3
    case 200:
      return 3;  // RGB888
    case 201:
    case 205:
    case 203:
      return 2;  // YUV422, YUYV, GRAY16
    case 202:
      return 1;  // GRAY8
    case -1:
      break;
    default:
      return 0;
  }
  switch (n.xnPixelFormat) {
    case 1:
      return 3;
    case 2:
    case 4:
      return 2;
    case 3:
      return 1;
    default:
      return 0;
  }
}

// The stream's OniPixelFormat; older files' xn formats mapped to theirs.
std::int64_t pixelFormatOf(const Node& n) {
  if (n.oniPixelFormat >= 0) return n.oniPixelFormat;
  switch (n.xnPixelFormat) {
    case 1:
      return 200;  // RGB24
    case 2:
      return 201;  // YUV422
    case 3:
      return 202;  // GRAY8
    case 4:
      return n.type == 2 ? 100 : 203;  // GRAY16: depth in mm
    default:
      return -1;
  }
}

std::string codecName(std::uint32_t c) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char ch = char((c >> (8 * i)) & 0xFF);
    s[std::size_t(i)] = ch >= 32 && ch < 127 ? ch : '.';
  }
  return s;
}

// ---- the codecs' streams (XnStreamCompression.cpp) ----------------------------
// Each is walked token by token; the same walk decodes when given an output
// (the reader) and only counts when not (the check).

// 16z: a first u16, then tokens: a byte < 0xE0 holds two 4-bit deltas (0x?D:
// only the first; 0x?F: the first, then a 7-bit delta byte or a big-endian
// full value), 0xFF a delta byte or full value, 0xE0-0xFE repeats the last
// value 2 (byte - 0xE0) times. With an embedded table (16zT) the values are
// indices into a table of u16 that comes first (a u16 count, then the
// entries), each of which must be inside it. Exactly `values` values, and the
// stream must end on a token boundary.
void walk16z(const std::string& p, std::uint64_t values, bool table, Fields& f,
             std::vector<std::uint16_t>* decoded = nullptr) {
  std::size_t at = 0;
  std::uint32_t entries = 0;
  if (table) {
    if (p.size() < 2) f.fail("16zT frame: no table");
    entries = std::uint32_t(std::uint8_t(p[0])) | std::uint32_t(std::uint8_t(p[1])) << 8;
    at = 2 + 2 * std::size_t(entries);
    if (entries == 0 || p.size() < at)
      f.fail("16zT frame: a table of " + std::to_string(entries) +
             " entries that the frame does not hold");
  }
  if (p.size() - at < 2) f.fail("16z frame: no first value");
  std::uint16_t v = std::uint16_t(std::uint8_t(p[at]) | std::uint8_t(p[at + 1]) << 8);
  at += 2;
  if (decoded) decoded->clear();
  std::uint64_t out = 0;
  auto emit = [&](std::uint64_t n) {
    if (table && v >= entries)
      f.fail("16zT frame: value " + std::to_string(out) + " indexes entry " + std::to_string(v) +
             " of a table of " + std::to_string(entries));
    out += n;
    if (out > values)
      f.fail("16z frame: more than the " + std::to_string(values) + " pixels of the frame");
    if (decoded) {
      const std::uint16_t value = table
                                      ? std::uint16_t(std::uint8_t(p[2 + 2 * std::size_t(v)]) |
                                                      std::uint8_t(p[3 + 2 * std::size_t(v)]) << 8)
                                      : v;
      decoded->insert(decoded->end(), std::size_t(n), value);
    }
  };
  emit(1);
  auto need = [&](std::size_t n) {
    if (p.size() - at < n) f.fail("16z frame: its last token is cut short");
  };
  auto deltaOrFull = [&] {  // after 0x?F or 0xFF
    need(1);
    const std::uint8_t b = std::uint8_t(p[at]);
    if (b & 0x80) {
      v = std::uint16_t(v - (int(b) - 192));
      at += 1;
    } else {
      need(2);
      v = std::uint16_t(b << 8 | std::uint8_t(p[at + 1]));
      at += 2;
    }
    emit(1);
  };
  while (at < p.size()) {
    const std::uint8_t c = std::uint8_t(p[at++]);
    if (c < 0xE0) {
      v = std::uint16_t(v - ((c >> 4) - 6));
      emit(1);
      const int low = c & 0x0F;
      if (low == 0x0F) {
        deltaOrFull();
      } else if (low != 0x0D) {
        v = std::uint16_t(v - (low - 6));
        emit(1);
      }
    } else if (c == 0xFF) {
      deltaOrFull();
    } else {
      emit(2 * std::uint64_t(c - 0xE0));
    }
  }
  if (out != values)
    f.fail("16z frame: " + std::to_string(out) + " pixels, the frame has " +
           std::to_string(values));
}

// 8z (images): a first byte, then tokens: < 0xE0 two 4-bit deltas (0x?D: the
// first only; 0x?F: the first, then a full byte); >= 0xF0 a full value from
// two nibbles, then as the low nibble says (0xF: another full byte, 0xD:
// nothing, else a delta); 0xE0-0xEF repeats the last 2 (byte - 0xE0) times.
// OpenNI2's decoder has no output bound at all: exactly `values` here.
void walk8z(const std::string& p, std::uint64_t values, Fields& f,
            std::vector<std::uint8_t>* decoded = nullptr) {
  if (p.empty()) f.fail("8z frame: empty");
  if (decoded) decoded->clear();
  std::uint8_t v = std::uint8_t(p[0]);
  std::size_t at = 1;
  std::uint64_t out = 0;
  auto emit = [&](std::uint64_t n) {
    out += n;
    if (out > values)
      f.fail("8z frame: more than the " + std::to_string(values) + " bytes of the frame");
    if (decoded) decoded->insert(decoded->end(), std::size_t(n), v);
  };
  emit(1);
  auto need = [&](std::size_t n) {
    if (p.size() - at < n) f.fail("8z frame: its last token is cut short");
  };
  auto byte = [&](std::size_t i) { return std::uint8_t(p[i]); };
  while (at < p.size()) {
    const std::uint8_t c = byte(at);
    if (c < 0xE0) {
      v = std::uint8_t(v - ((c >> 4) - 6));
      emit(1);
      const int low = c & 0x0F;
      if (low == 0x0F) {
        need(2);
        v = byte(at + 1);
        emit(1);
        at += 2;
      } else {
        if (low != 0x0D) {
          v = std::uint8_t(v - (low - 6));
          emit(1);
        }
        at += 1;
      }
    } else if (c >= 0xF0) {
      need(2);
      v = std::uint8_t((c & 0x0F) << 4 | byte(at + 1) >> 4);
      emit(1);
      const int low = byte(at + 1) & 0x0F;
      if (low == 0x0F) {
        need(3);
        v = byte(at + 2);
        emit(1);
        at += 3;
      } else {
        if (low != 0x0D) {
          v = std::uint8_t(v - (low - 6));
          emit(1);
        }
        at += 2;
      }
    } else {
      emit(2 * std::uint64_t(c - 0xE0));
      at += 1;
    }
  }
  if (out != values)
    f.fail("8z frame: " + std::to_string(out) + " bytes, the frame has " + std::to_string(values));
}

// JPEG: SOI, then marker segments whose lengths stay inside the frame (the
// player's skip function does not bound them), a frame header of the
// stream's size, entropy-coded data after SOS, and EOI.
void walkJpeg(const std::string& p, int width, int height, Fields& f) {
  auto byte = [&](std::size_t i) { return std::uint8_t(p[i]); };
  if (p.size() < 4 || byte(0) != 0xFF || byte(1) != 0xD8) f.fail("JPEG frame: no SOI marker");
  std::size_t at = 2;
  bool sized = false;
  while (true) {
    if (at >= p.size() || byte(at) != 0xFF) f.fail("JPEG frame: a marker was expected");
    while (at < p.size() && byte(at) == 0xFF) ++at;
    if (at >= p.size()) f.fail("JPEG frame: ends inside a marker");
    const std::uint8_t m = byte(at++);
    if (m == 0xD9) break;                                 // EOI
    if ((m >= 0xD0 && m <= 0xD7) || m == 0x01) continue;  // RSTn, TEM: no length
    if (p.size() - at < 2) f.fail("JPEG frame: a segment's length is cut short");
    const std::size_t length = std::size_t(byte(at)) << 8 | byte(at + 1);
    if (length < 2 || p.size() - at < length)
      f.fail("JPEG frame: a segment of " + std::to_string(length) + " bytes past its end");
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      if (length < 8) f.fail("JPEG frame: a frame header of " + std::to_string(length) + " bytes");
      const int h = byte(at + 3) << 8 | byte(at + 4), w = byte(at + 5) << 8 | byte(at + 6);
      if (w != width || h != height)
        f.fail("JPEG frame: " + std::to_string(w) + "x" + std::to_string(h) + ", the stream is " +
               std::to_string(width) + "x" + std::to_string(height));
      sized = true;
    }
    at += length;
    if (m == 0xDA) {  // entropy-coded data up to the next marker that is not RSTn or a stuffed 0
      while (true) {
        while (at < p.size() && byte(at) != 0xFF) ++at;
        if (p.size() - at < 2) f.fail("JPEG frame: ends inside its image data (no EOI)");
        const std::uint8_t n = byte(at + 1);
        if (n == 0x00 || (n >= 0xD0 && n <= 0xD7) || n == 0xFF) {
          at += n == 0xFF ? 1 : 2;
          continue;
        }
        break;
      }
    }
  }
  if (!sized) f.fail("JPEG frame: no frame header");
}

// `payload` is empty for uncompressed frames (only their size is checked).
void checkFrame(std::uint32_t codec, int width, int height, std::uint64_t frameBytes,
                const std::string& payload, std::uint64_t payloadSize, Fields& f) {
  const std::uint64_t pixels = std::uint64_t(width) * std::uint64_t(height);
  if (codec == fourCc("JPEG")) return walkJpeg(payload, width, height, f);
  if (frameBytes == 0) f.fail("a frame of a pixel format this check cannot size");
  if (codec == fourCc("NONE")) {
    if (payloadSize != frameBytes)
      f.fail("an uncompressed frame of " + std::to_string(payloadSize) + " bytes; " +
             std::to_string(width) + "x" + std::to_string(height) + " has " +
             std::to_string(frameBytes));
  } else if (codec == fourCc("16zP") || codec == fourCc("16zT")) {
    if (frameBytes != 2 * pixels) f.fail("a 16z stream whose pixels are not 2 bytes");
    walk16z(payload, pixels, codec == fourCc("16zT"), f);
  } else if (codec == fourCc("Im8z")) {
    walk8z(payload, frameBytes, f);
  } else {
    f.fail("codec '" + codecName(codec) + "'");
  }
}

std::uint64_t frameBytesOf(const Node& n) {
  return std::uint64_t(n.width) * std::uint64_t(n.height) * std::uint64_t(bytesPerPixel(n));
}

// What the player sizes a stream's frames by, checked when it becomes ready
// and again whenever one of them changes after that.
void checkStreamSizes(const Node& n, Fields& f) {
  if (!isGenerator(n.type)) return;
  if (n.width == 0) f.fail("stream " + n.name + " is ready without xnMapOutputMode");
  if (n.codec != fourCc("JPEG") && bytesPerPixel(n) == 0)
    f.fail("stream " + n.name + ": pixel format " +
           std::to_string(n.oniPixelFormat >= 0 ? n.oniPixelFormat : n.xnPixelFormat) +
           " (none or unknown)");
  const std::uint64_t bytes = frameBytesOf(n);
  if (bytes > kDataMaxSize) f.fail("stream " + n.name + ": frames larger than the player's buffer");
  if (n.requiredFrameSize > 0 && n.codec != fourCc("JPEG") &&
      std::uint64_t(n.requiredFrameSize) != bytes)
    f.fail("stream " + n.name + ": oniRequiredFrameSize " + std::to_string(n.requiredFrameSize) +
           ", its mode and format give " + std::to_string(bytes));
}

std::vector<OniStreamLayout> check(Bytes& file, const std::string& where, OniFrames frames) {
  auto failAt = [&](std::uint64_t at, const std::string& m) -> DataError {
    return DataError(where + ": record at byte " + std::to_string(at) + ": " + m);
  };
  if (file.size() < 24) throw DataError(where + ": not an OpenNI recording (too short)");
  char header[24];
  file.read(0, header, 24);
  if (std::memcmp(header, "NI10", 4) != 0)
    throw DataError(where + ": not an OpenNI recording (no NI10 magic)");
  const int major = std::uint8_t(header[4]), minor = std::uint8_t(header[5]);
  std::uint16_t maintenance;
  std::uint32_t build, maxNodeId;
  std::uint64_t maxTimestamp;
  std::memcpy(&maintenance, header + 6, 2);
  std::memcpy(&build, header + 8, 4);
  std::memcpy(&maxTimestamp, header + 12, 8);
  std::memcpy(&maxNodeId, header + 20, 4);
  // The player reads 1.0.0.4 to 1.0.1.0 (its comparison wraps on other
  // builds); 1.0.1.x has 64-bit positions, older files 32-bit ones.
  const bool v1010 = major == 1 && minor == 0 && maintenance == 1 && build == 0;
  const bool old = major == 1 && minor == 0 && maintenance == 0 && (build == 4 || build == 5);
  if (!v1010 && !old)
    throw DataError(where + ": OpenNI file version " + std::to_string(major) + "." +
                    std::to_string(minor) + "." + std::to_string(maintenance) + "." +
                    std::to_string(build) + " (1.0.0.4, 1.0.0.5 and 1.0.1.0 are read)");
  if (maxNodeId >= kMaxNodes)
    throw DataError(where + ": header: max node id " + std::to_string(maxNodeId) + " (at most " +
                    std::to_string(kMaxNodes - 1) + ")");
  const std::uint32_t headerSize = v1010 ? 28 : 24;
  const std::uint32_t positionSize = v1010 ? 8 : 4;

  std::map<std::uint32_t, Node> nodes;
  std::uint64_t at = 24;
  bool ended = false;
  while (!ended) {
    if (file.size() - at < headerSize) throw failAt(at, "cut short (no END record)");
    char h[28];
    file.read(at, h, headerSize);
    std::uint32_t magic, type, nodeId, fieldsSize, payloadSize;
    std::memcpy(&magic, h, 4), std::memcpy(&type, h + 4, 4), std::memcpy(&nodeId, h + 8, 4);
    std::memcpy(&fieldsSize, h + 12, 4), std::memcpy(&payloadSize, h + 16, 4);
    std::uint64_t undo = 0;
    if (v1010) {
      std::memcpy(&undo, h + 20, 8);
    } else {
      std::uint32_t u;
      std::memcpy(&u, h + 20, 4);
      undo = u;
    }
    if (magic != kRecordMagic) throw failAt(at, "no record magic (NIR)");
    if (fieldsSize < headerSize || fieldsSize - headerSize > kMaxPropertyBytes + 2 * kMaxNameLength)
      throw failAt(at, "fields of " + std::to_string(fieldsSize) + " bytes");
    if (std::uint64_t(fieldsSize) + payloadSize > kRecordMaxSize)
      throw failAt(at, "a record of " + std::to_string(std::uint64_t(fieldsSize) + payloadSize) +
                           " bytes (the player's buffer holds " + std::to_string(kRecordMaxSize) +
                           ")");
    const std::uint64_t next = at + fieldsSize + payloadSize;
    if (next > file.size())
      throw failAt(at, "runs past the end of the file (" + std::to_string(file.size()) +
                           " bytes): truncated?");
    std::string raw(fieldsSize - headerSize, '\0');
    file.read(at + headerSize, raw.data(), raw.size());
    Fields f(std::move(raw), where + ": record at byte " + std::to_string(at));
    if (type != kEnd && nodeId > maxNodeId)
      f.fail("node " + std::to_string(nodeId) + " past the header's max node id " +
             std::to_string(maxNodeId));
    // The player follows undo positions back (and loops on one that does
    // not go back, or handles whatever record it lands on): each must be
    // what OpenNI2's recorder writes (OniFileRecorder.cpp), checked per
    // record type below; 0 for the records that have none.
    auto undoMustBe = [&](std::uint64_t want, const char* what) {
      if (undo != want)
        f.fail("its undo position " + std::to_string(undo) + " is not " + what + " (" +
               std::to_string(want) + ")");
    };
    auto nodeOf = [&]() -> Node& {
      auto it = nodes.find(nodeId);
      if (it == nodes.end() || it->second.removed)
        f.fail("node " + std::to_string(nodeId) + " was not added");
      return it->second;
    };
    auto noPayload = [&](const char* record) {
      if (payloadSize != 0) f.fail(std::string(record) + " with a payload");
    };
    switch (type) {
      case kNodeAdded1004:
      case kNodeAdded1005:
      case kNodeAdded: {
        if (nodes.contains(nodeId) && !nodes[nodeId].removed)
          f.fail("node " + std::to_string(nodeId) + " added twice");
        Node n;
        n.id = nodeId;
        n.name = f.string("node name");
        n.type = f.get<std::int32_t>("node type");
        n.codec = f.get<std::uint32_t>("codec");
        n.frames = ~0u;  // 1.0.0.4 records have no count
        if (type != kNodeAdded1004) {
          n.frames = f.get<std::uint32_t>("frame count");
          f.get<std::uint64_t>("first timestamp");
          f.get<std::uint64_t>("last timestamp");
        }
        if (type == kNodeAdded)
          n.seekTableAt = v1010 ? f.get<std::uint64_t>("seek table position")
                                : f.get<std::uint32_t>("seek table position");
        f.end("NODE_ADDED");
        noPayload("NODE_ADDED");
        if (n.type != 1 && !isGenerator(n.type))
          f.fail("node type " + std::to_string(n.type) + " (1 device, 2 depth, 3 image, 5 IR)");
        if (isGenerator(n.type)) {
          static const char* known[] = {"NONE", "16zP", "16zT", "Im8z", "JPEG"};
          if (std::none_of(std::begin(known), std::end(known),
                           [&](const char* k) { return fourCc(k) == n.codec; }))
            f.fail("codec '" + codecName(n.codec) + "' (NONE, 16zP, 16zT, Im8z, JPEG are played)");
          if (n.codec == fourCc("16zT") && n.type != 2)
            f.fail("16zT codec on a stream that is not depth");
        }
        undoMustBe(0, "0");
        n.addedAt = at;
        nodes[nodeId] = std::move(n);
        break;
      }
      case kIntProperty:
      case kRealProperty:
      case kStringProperty:
      case kGeneralProperty: {
        Node& n = nodeOf();
        const std::string name = f.string("property name");
        {
          const auto last = n.propertyAt.find(name);
          undoMustBe(last == n.propertyAt.end() ? 0 : last->second,
                     "0 or the last record of the same property");
          n.propertyAt[name] = at;
        }
        const auto size = f.get<std::uint32_t>("property size");
        if (size > kMaxPropertyBytes)
          f.fail("property " + name + " of " + std::to_string(size) + " bytes");
        const std::string data = f.bytes(size, "property data");
        f.end("property");
        noPayload("a property");
        if ((type == kIntProperty || type == kRealProperty) && size != 8)
          f.fail("property " + name + ": " + std::to_string(size) + " bytes, a number has 8");
        if (type == kStringProperty && (size == 0 || data.back() != '\0'))
          f.fail("string property " + name + " does not end in a NUL");
        auto exact = [&](std::uint32_t want) {
          if (size != want)
            f.fail("property " + name + ": " + std::to_string(size) + " bytes, not " +
                   std::to_string(want));
        };
        std::int64_t value = 0;
        if (type == kIntProperty) std::memcpy(&value, data.data(), 8);
        if (type == kGeneralProperty && name == "xnMapOutputMode") {
          exact(12);
          std::uint32_t w, hgt;
          std::memcpy(&w, data.data(), 4), std::memcpy(&hgt, data.data() + 4, 4);
          if (w < 1 || hgt < 1 || w > 1600 || hgt > 1200)
            f.fail("xnMapOutputMode: " + std::to_string(w) + "x" + std::to_string(hgt) +
                   " (1x1 to 1600x1200)");
          n.width = int(w), n.height = int(hgt);
          std::uint32_t fps;
          std::memcpy(&fps, data.data() + 8, 4);
          n.fps = fps <= 1000 ? int(fps) : 0;
        } else if (type == kGeneralProperty && name == "xnFOV") {
          exact(16);
          std::memcpy(&n.hfov, data.data(), 8), std::memcpy(&n.vfov, data.data() + 8, 8);
        } else if (type == kGeneralProperty && name == "xnCropping") {
          exact(12);
          std::int32_t enabled;
          std::memcpy(&enabled, data.data(), 4);
          n.cropping = enabled != 0;
        } else if (type == kIntProperty && name == "oniPixelFormat") {
          n.oniPixelFormat = value;
        } else if (type == kIntProperty && name == "xnPixelFormat") {
          n.xnPixelFormat = value;
        } else if (type == kIntProperty &&
                   (name == "oniRequiredFrameSize" || name == "RequiredDataSize")) {
          if (value < 0 || std::uint64_t(value) > kDataMaxSize)
            f.fail(name + " " + std::to_string(value) + " (at most " +
                   std::to_string(kDataMaxSize) + ")");
          n.requiredFrameSize = value;
        }
        if (n.ready) checkStreamSizes(n, f);  // a mode or format changed while it plays
        break;
      }
      case kNodeStateReady: {
        Node& n = nodeOf();
        undoMustBe(0, "0");
        f.end("NODE_STATE_READY");
        noPayload("NODE_STATE_READY");
        checkStreamSizes(n, f);
        n.ready = true;
        break;
      }
      case kNodeDataBegin: {
        nodeOf();
        undoMustBe(0, "0");
        f.get<std::uint32_t>("frame count");
        f.get<std::uint64_t>("last timestamp");
        f.end("NODE_DATA_BEGIN");
        noPayload("NODE_DATA_BEGIN");
        break;
      }
      case kNewData: {
        Node& n = nodeOf();
        const auto timestamp = f.get<std::uint64_t>("timestamp");
        const auto frameId = f.get<std::uint32_t>("frame id");
        f.end("NEW_DATA");
        // The player decodes with the node's codec: a node without one (not
        // a stream, or not ready yet) would be a null call.
        if (!isGenerator(n.type) || !n.ready)
          f.fail("a frame for node " + std::to_string(nodeId) + ", which is not a ready stream");
        if (timestamp > maxTimestamp) f.fail("a timestamp past the header's last");
        if (frameId < 1 || (n.frames != ~0u && frameId > n.frames))
          f.fail("frame id " + std::to_string(frameId) + " of " + std::to_string(n.frames));
        if (frameId <= n.lastFrameId)
          f.fail("frame id " + std::to_string(frameId) + " after frame id " +
                 std::to_string(n.lastFrameId) + " (they must increase)");
        undoMustBe(n.lastDataAt, "the stream's previous frame");
        std::string payload;
        if (n.codec != fourCc("NONE") && frames == OniFrames::Walked) {
          payload.resize(payloadSize);  // an uncompressed frame's size is all there is
          file.read(at + fieldsSize, payload.data(), payload.size());
          checkFrame(n.codec, n.width, n.height, frameBytesOf(n), payload, payloadSize, f);
        } else if (n.codec == fourCc("NONE")) {
          checkFrame(n.codec, n.width, n.height, frameBytesOf(n), payload, payloadSize, f);
        }
        n.frameAt[frameId] = at;
        n.records[frameId] = {at + fieldsSize, payloadSize, timestamp, n.width, n.height};
        n.lastDataAt = at;
        n.lastFrameId = frameId;
        ++n.newData;
        break;
      }
      case kNodeRemoved: {
        Node& n = nodeOf();
        undoMustBe(n.addedAt, "its NODE_ADDED");
        f.end("NODE_REMOVED");
        noPayload("NODE_REMOVED");
        n.removed = true;
        break;
      }
      case kSeekTable: {
        auto it = nodes.find(nodeId);
        if (it == nodes.end())
          f.fail("a seek table for node " + std::to_string(nodeId) + ", never added");
        Node& n = it->second;
        undoMustBe(0, "0");
        f.end("SEEK_TABLE");
        // Read only where NODE_ADDED points (the player skips others), but
        // each one is held to the frames it indexes.
        const std::uint64_t entry = 12 + positionSize;
        if (payloadSize != (std::uint64_t(n.frames) + 1) * entry)
          f.fail("a seek table of " + std::to_string(payloadSize) + " bytes for " +
                 std::to_string(n.frames) + " frames");
        std::string table(payloadSize, '\0');
        file.read(at + fieldsSize, table.data(), table.size());
        // Entry 0 is empty, as the recorder writes it (frames count from 1):
        // the player can land on it, so it must not point anywhere.
        if (std::any_of(table.begin(), table.begin() + std::ptrdiff_t(entry),
                        [](char c) { return c != 0; }))
          f.fail("seek table entry 0 is not empty");
        std::uint64_t lastTimestamp = 0;
        for (std::uint32_t k = 1; k <= n.frames; ++k) {
          std::uint64_t pos = 0, timestamp = 0;
          std::memcpy(&timestamp, table.data() + k * entry, 8);
          std::memcpy(&pos, table.data() + k * entry + 12, positionSize);
          const auto found = n.frameAt.find(k);
          if (found == n.frameAt.end() || found->second != pos)
            f.fail("seek table entry " + std::to_string(k) + " is not frame " + std::to_string(k) +
                   "'s record");
          if (timestamp < lastTimestamp)
            f.fail("seek table entry " + std::to_string(k) + ": its timestamp goes back");
          lastTimestamp = timestamp;
        }
        n.seekTables.insert(at);
        break;
      }
      case kEnd:
        undoMustBe(0, "0");
        f.end("END");
        noPayload("END");
        ended = true;
        break;
      default:
        f.fail("record type " + std::to_string(type) + " (not one the player reads)");
    }
    at = next;
  }

  std::vector<OniStreamLayout> out;
  for (const auto& [id, n] : nodes) {
    // The player reads on at open until every node is ready (and, repeating,
    // would do so for ever).
    if (!n.ready)
      throw DataError(where + ": node " + std::to_string(id) + " (" + n.name + ") is never ready");
    if (!isGenerator(n.type)) continue;
    const std::string w = where + ": stream " + n.name + " (node " + std::to_string(id) + ")";
    if (n.seekTableAt != 0 && !n.seekTables.contains(n.seekTableAt))
      throw DataError(w + ": its seek table position " + std::to_string(n.seekTableAt) +
                      " is not its seek table");
    if (n.frames != ~0u && n.newData != n.frames)
      throw DataError(w + ": " + std::to_string(n.newData) + " frames, its NODE_ADDED says " +
                      std::to_string(n.frames));
    OniStreamLayout l;
    l.node = id, l.type = n.type, l.name = n.name, l.codec = codecName(n.codec);
    l.width = n.width, l.height = n.height, l.frameBytes = frameBytesOf(n), l.frames = n.newData;
    l.pixelFormat = pixelFormatOf(n);
    l.fps = n.fps;
    // A field of view is an angle in (0, pi); anything else is none (and
    // would not even convert to the float OpenNI2 reports it as).
    auto angle = [](double a) { return a > 0.0 && a < 3.14159 ? a : 0.0; };
    l.hfovRad = angle(n.hfov);
    l.vfovRad = angle(n.vfov);
    for (const auto& [frameId, r] : n.records) l.records.push_back(r);
    out.push_back(std::move(l));
  }
  if (std::none_of(out.begin(), out.end(), [](const OniStreamLayout& s) { return s.type == 2; }))
    throw DataError(where + ": no depth stream");
  return out;
}

}  // namespace

void checkOniFrame(const OniStreamLayout& stream, std::string_view payload,
                   const std::string& where) {
  if (stream.codec.size() != 4) throw InvalidArgument(where + ": codec '" + stream.codec + "'");
  if (stream.width < 1 || stream.height < 1 || stream.width > 1600 || stream.height > 1200)
    throw InvalidArgument(where + ": a stream of " + std::to_string(stream.width) + "x" +
                          std::to_string(stream.height));
  Fields f({}, where);
  checkFrame(fourCc(stream.codec.c_str()), stream.width, stream.height, stream.frameBytes,
             std::string(payload), payload.size(), f);
}

std::vector<std::uint8_t> decodeOniFrame(const OniStreamLayout& stream, std::string_view payload,
                                         const std::string& where) {
  checkOniFrame(stream, payload, where);
  Fields f({}, where);
  const std::string p(payload);
  std::vector<std::uint8_t> out;
  if (stream.codec == "NONE") {
    out.assign(p.begin(), p.end());
  } else if (stream.codec == "16zP" || stream.codec == "16zT") {
    std::vector<std::uint16_t> v;
    walk16z(p, std::uint64_t(stream.width) * std::uint64_t(stream.height), stream.codec == "16zT",
            f, &v);
    out.resize(v.size() * 2);
    std::memcpy(out.data(), v.data(), out.size());  // x86 and ARM Linux are little-endian
  } else if (stream.codec == "Im8z") {
    walk8z(p, stream.frameBytes, f, &out);
  } else {  // JPEG
    const cv::Mat bgr = cv::imdecode(
        cv::Mat(1, int(p.size()), CV_8UC1, const_cast<char*>(p.data())), cv::IMREAD_COLOR);
    if (bgr.empty() || bgr.cols != stream.width || bgr.rows != stream.height)
      throw DataError(where + ": JPEG frame: not decodable at " + std::to_string(stream.width) +
                      "x" + std::to_string(stream.height));
    out.resize(std::size_t(stream.width) * std::size_t(stream.height) * 3);
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        std::uint8_t* o =
            out.data() + (std::size_t(y) * std::size_t(bgr.cols) + std::size_t(x)) * 3;
        o[0] = c[2], o[1] = c[1], o[2] = c[0];
      }
  }
  return out;
}

std::vector<OniStreamLayout> checkOniRecording(std::string_view bytes, const std::string& where) {
  MemoryBytes b(bytes);
  return check(b, where, OniFrames::Walked);
}

std::vector<OniStreamLayout> checkOniRecording(const fs::path& file, OniFrames frames) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(file.string() + ": missing");
  FileBytes b(file);
  return check(b, file.string(), frames);
}

// ---- the reader ----------------------------------------------------------------

struct OniFileSource::Impl {
  std::string where;
  std::ifstream in;
  OniStreamLayout depth, color;
  bool hasColor = false;
  double depthScale = 0.001;
  CameraIntrinsics camera;
  std::size_t index = 0;

  std::string payload(const OniStreamLayout::Frame& r) {
    std::string p(r.payloadSize, '\0');
    in.seekg(std::streamoff(r.payloadAt));
    in.read(p.data(), std::streamsize(p.size()));
    if (!in) throw DataError(where + ": frame " + std::to_string(index) + ": read failed");
    return p;
  }
  // The stream as it was when frame r was written (its mode may change).
  static OniStreamLayout at(OniStreamLayout s, const OniStreamLayout::Frame& r, int bytesPerPixel) {
    s.width = r.width, s.height = r.height;
    s.frameBytes = std::uint64_t(r.width) * std::uint64_t(r.height) * std::uint64_t(bytesPerPixel);
    return s;
  }
};

OniFileSource::OniFileSource(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.where = file.string();
  // Each compressed frame is walked when it is decoded (decodeOniFrame), so
  // opening needs only the records: a long 16zT recording opens at once.
  const auto streams = checkOniRecording(file, OniFrames::WhenRead);
  const OniStreamLayout* d = nullptr;
  const OniStreamLayout* c = nullptr;
  for (const auto& s : streams) {
    if (s.type == 2 && !d) d = &s;
    if (s.type == 3 && !c) c = &s;
  }
  m.depth = *d;  // the check refuses a file without one
  if (m.depth.pixelFormat != 100 && m.depth.pixelFormat != 101)
    throw DataError(m.where + ": depth pixel format " + std::to_string(m.depth.pixelFormat) +
                    " is not DEPTH_1_MM or DEPTH_100_UM");
  m.depthScale = m.depth.pixelFormat == 100 ? 0.001 : 0.0001;
  if (c) {
    if (c->pixelFormat != 200 || c->width != m.depth.width || c->height != m.depth.height)
      throw DataError(m.where + ": color stream is not RGB888 at the depth's size");
    m.color = *c;
    m.hasColor = true;
  }
  CameraIntrinsics& cam = m.camera;
  cam.width = m.depth.width;
  cam.height = m.depth.height;
  cam.fps = m.depth.fps > 0 ? m.depth.fps : 30.0;
  // As OpenNi2Source: OpenNI2 gives the fields of view as floats, the
  // principal point is the centre.
  const float hfov = float(m.depth.hfovRad), vfov = float(m.depth.vfovRad);
  // No field of view (0): 525, as OpenNi2Source falls back to.
  cam.fx = hfov > 0 ? cam.width / (2.0 * std::tan(double(hfov) / 2.0)) : 0.0;
  cam.fy = vfov > 0 ? cam.height / (2.0 * std::tan(double(vfov) / 2.0)) : 0.0;
  cam.cx = (cam.width - 1) / 2.0;
  cam.cy = (cam.height - 1) / 2.0;
  cam.depthScale = m.depthScale;
  if (!(cam.fx > 0) || !std::isfinite(cam.fx) || !(cam.fy > 0) || !std::isfinite(cam.fy))
    cam.fx = cam.fy = 525.0;
  m.in.open(file, std::ios::binary);
  if (!m.in) throw DataError(m.where + ": cannot be read");
}

OniFileSource::~OniFileSource() = default;
std::string OniFileSource::name() const { return impl_->where; }
const CameraIntrinsics& OniFileSource::camera() const { return impl_->camera; }
std::int64_t OniFileSource::frameCount() const { return std::int64_t(impl_->depth.records.size()); }

std::optional<RgbdFrame> OniFileSource::read() {
  Impl& m = *impl_;
  if (m.index >= m.depth.records.size()) return std::nullopt;
  const std::string frame = "frame " + std::to_string(m.index);
  const auto& dr = m.depth.records[m.index];
  if (dr.width != m.camera.width || dr.height != m.camera.height)
    throw DataError(m.where + ": " + frame + ": depth frame size changed");
  const auto depth =
      decodeOniFrame(Impl::at(m.depth, dr, 2), m.payload(dr), m.where + ": " + frame);
  RgbdFrame f;
  f.index = std::int64_t(m.index);
  f.timestampS = double(dr.timestampUs) * 1e-6;
  f.camera = m.camera;
  f.depthM = Image<float>(m.camera.width, m.camera.height);
  for (std::size_t i = 0; i < f.depthM.pixelCount(); ++i) {
    std::uint16_t v;
    std::memcpy(&v, depth.data() + 2 * i, 2);
    f.depthM.data()[i] = float(double(v) * m.depthScale);
  }
  if (m.hasColor) {
    if (m.index >= m.color.records.size())
      throw DataError(m.where + ": " + frame + ": the color stream has only " +
                      std::to_string(m.color.records.size()) + " frames");
    const auto& cr = m.color.records[m.index];
    if (cr.width != m.camera.width || cr.height != m.camera.height)
      throw DataError(m.where + ": " + frame + ": color frame size changed");
    const auto rgb =
        decodeOniFrame(Impl::at(m.color, cr, 3), m.payload(cr), m.where + ": " + frame);
    f.color = Image<Rgb8>(m.camera.width, m.camera.height);
    std::memcpy(f.color.data(), rgb.data(), rgb.size());  // Rgb8 is packed R, G, B
  }
  ++m.index;
  return f;
}

}  // namespace adhuc::openni2
