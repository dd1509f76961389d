// The .oni structure check (host/sources/oni_file.cpp): the recordings the
// writer makes pass it with their streams; each way a file could mislead
// OpenNI2's player is refused with the file, the record and the field named;
// the frames of every codec the player decodes are walked token by token.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "adhuc/sources/openni2.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;
using openni2::checkOniFrame;
using openni2::checkOniRecording;
using openni2::OniStreamLayout;

namespace {

CameraIntrinsics tinyCamera() {
  CameraIntrinsics c;
  c.width = 32, c.height = 24;
  c.fx = c.fy = 26.25;
  c.cx = 15.5, c.cy = 11.5;
  return c;
}

std::string writtenRecording(const fs::path& dir, bool color, int frames,
                             openni2::DepthCodec codec = openni2::DepthCodec::None) {
  const fs::path p = dir / "written.oni";
  openni2::OniWriter w(p, tinyCamera(), color, codec);
  for (int i = 0; i < frames; ++i) {
    RgbdFrame f;
    f.index = i;
    f.camera = tinyCamera();
    f.depthM = Image<float>(32, 24, 1.0f + 0.1f * float(i));
    if (color) f.color = Image<Rgb8>(32, 24, Rgb8{10, 20, std::uint8_t(30 + i)});
    w.write(f);
  }
  w.close();
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Record {
  std::size_t at;
  std::uint32_t type, node, fieldsSize, payloadSize;
};

// The writer's records in order (1.0.1.0: 28-byte headers), up to END.
std::vector<Record> records(const std::string& b) {
  std::vector<Record> out;
  for (std::size_t at = 24; at + 28 <= b.size();) {
    Record r{at, 0, 0, 0, 0};
    std::memcpy(&r.type, b.data() + at + 4, 4);
    std::memcpy(&r.node, b.data() + at + 8, 4);
    std::memcpy(&r.fieldsSize, b.data() + at + 12, 4);
    std::memcpy(&r.payloadSize, b.data() + at + 16, 4);
    out.push_back(r);
    if (r.type == 0x0B) break;
    at += r.fieldsSize + r.payloadSize;
  }
  return out;
}

const Record& nth(const std::vector<Record>& rs, std::uint32_t type, int n,
                  std::uint32_t node = 0) {
  for (const auto& r : rs)
    if (r.type == type && (node == 0 || r.node == node) && n-- == 0) return r;
  throw std::runtime_error("no such record");
}

template <class T>
std::string with(std::string b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
  return b;
}

// Where a property's data starts: after its name's length, name and NUL, and size.
std::size_t propertyData(const std::string& b, const std::string& name) {
  return b.find(name + std::string(1, '\0')) + name.size() + 1 + 4;
}

void expectRefused(const std::string& bytes, const std::string& needle) {
  try {
    checkOniRecording(bytes, "x.oni");
    ADD_FAILURE() << "accepted: " << needle;
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("x.oni: ", 0), 0u) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

OniStreamLayout stream(int type, const char* codec, int width, int height,
                       std::uint64_t frameBytes) {
  OniStreamLayout s;
  s.type = type, s.codec = codec, s.width = width, s.height = height, s.frameBytes = frameBytes;
  return s;
}

}  // namespace

TEST(OniCheck, WrittenRecordingsPassWithTheirStreams) {
  TempDir tmp;
  const auto both = checkOniRecording(writtenRecording(tmp.path, true, 3), "c.oni");
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].name, "Depth");
  EXPECT_EQ(both[0].type, 2);
  EXPECT_EQ(both[0].codec, "NONE");
  EXPECT_EQ(both[0].width, 32);
  EXPECT_EQ(both[0].height, 24);
  EXPECT_EQ(both[0].frameBytes, 32u * 24 * 2);
  EXPECT_EQ(both[0].frames, 3u);
  EXPECT_EQ(both[1].name, "Image");
  EXPECT_EQ(both[1].type, 3);
  EXPECT_EQ(both[1].frameBytes, 32u * 24 * 3);
  EXPECT_EQ(both[1].frames, 3u);
  EXPECT_EQ(checkOniRecording(writtenRecording(tmp.path, false, 2), "d.oni").size(), 1u);
  // From a file, as OpenNi2Source reads it.
  { std::ofstream(tmp.path / "r.oni", std::ios::binary) << writtenRecording(tmp.path, true, 2); }
  EXPECT_EQ(checkOniRecording(tmp.path / "r.oni").size(), 2u);
  EXPECT_THROW(checkOniRecording(tmp.path / "absent.oni"), DataError);
}

TEST(OniCheck, EachWayToMisleadThePlayerIsRefused) {
  TempDir tmp;
  const std::string good = writtenRecording(tmp.path, true, 3);
  const auto rs = records(good);
  ASSERT_EQ(rs.back().type, 0x0Bu);
  const Record& added = rs.front();  // NODE_ADDED of node 1, Depth
  ASSERT_EQ(added.type, 0x0Du);

  expectRefused("NI10", "too short");
  expectRefused(with(good, 0, 'X'), "no NI10 magic");
  expectRefused(with(good, 6, std::uint16_t(2)), "OpenNI file version 1.0.2.0");
  expectRefused(with(good, 20, std::uint32_t(1000)), "max node id 1000");
  expectRefused(with(good, 24, std::uint32_t(0)), "record at byte 24: no record magic");
  expectRefused(with(good, 24 + 12, std::uint32_t(0x7fffffff)), "fields of 2147483647 bytes");
  expectRefused(with(good, 24 + 12, std::uint32_t(27)), "fields of 27 bytes");
  expectRefused(with(good, 24 + 16, std::uint32_t(0xfffffff0)), "a record of");
  // A property record of another type the player does not know.
  expectRefused(with(good, rs[1].at + 4, std::uint32_t(0x55)), "record type 85");
  // The node's name: its length (0, past the player's 80), its NUL.
  expectRefused(with(good, 24 + 28, std::uint32_t(0)), "a name of 0 bytes");
  expectRefused(with(good, 24 + 28, std::uint32_t(200)), "a name of 200 bytes");
  expectRefused(with(good, 24 + 28 + 4 + 5, 'x'), "does not end in a NUL");
  expectRefused(with(good, 24 + 28 + 4 + 6, std::int32_t(9)), "node type 9");
  expectRefused(with(good, 24 + 28 + 4 + 6 + 4, std::uint32_t(0x44434241)), "codec 'ABCD'");
  expectRefused(with(good, 24 + 28 + 4 + 6 + 4, std::uint32_t(0)), "codec '....'");
  // The mode the frames are sized by, and the size the player allocates.
  const std::size_t mode = propertyData(good, "xnMapOutputMode");
  expectRefused(with(good, mode, std::uint32_t(0)), "xnMapOutputMode: 0x24");
  expectRefused(with(good, mode, std::uint32_t(5000)), "xnMapOutputMode: 5000x24");
  expectRefused(with(good, mode + 4, std::uint32_t(23)),
                "oniRequiredFrameSize 1536, its mode and format give 1472");
  expectRefused(with(good, propertyData(good, "oniRequiredFrameSize"), std::uint64_t(9000000)),
                "oniRequiredFrameSize 9000000");
  expectRefused(with(good, propertyData(good, "xnFOV") - 4, std::uint32_t(15)),
                "1 bytes past its fields");
  // Frames: their ids against the stream's count, their undo chain.
  const Record& frame0 = nth(rs, 0x0A, 0, 1);
  const Record& frame1 = nth(rs, 0x0A, 1, 1);
  expectRefused(with(good, frame0.at + 28 + 8, std::uint32_t(0)), "frame id 0 of 3");
  expectRefused(with(good, frame0.at + 28 + 8, std::uint32_t(99)), "frame id 99 of 3");
  expectRefused(with(good, frame1.at + 28 + 8, std::uint32_t(1)),
                "frame id 1 after frame id 1 (they must increase)");
  expectRefused(with(good, frame1.at + 20, std::uint64_t(frame1.at)),
                "is not the stream's previous frame");
  expectRefused(with(good, frame1.at + 20, std::uint64_t(frame0.at + 5)),
                "is not the stream's previous frame");
  expectRefused(with(good, frame0.at + 20, std::uint64_t(24)),
                "is not the stream's previous frame");
  // Other undo positions, as the recorder writes them: a property's points at
  // the same property's last record, NODE_REMOVED's at its NODE_ADDED.
  expectRefused(with(good, rs[1].at + 20, std::uint64_t(24)),
                "its undo position 24 is not 0 or the last record of the same property");
  expectRefused(with(good, nth(rs, 0x07, 0, 1).at + 20, std::uint64_t(rs[1].at)),
                "is not its NODE_ADDED");
  expectRefused(with(good, nth(rs, 0x09, 0, 1).at + 20, std::uint64_t(24)), "is not 0");
  expectRefused(with(good, added.at + added.fieldsSize - 8 - 8 - 8 - 4, std::uint32_t(2)),
                "frame id 3 of 2");
  // Node 1 never made ready (its NODE_STATE_READY given to node 2): its
  // frames would reach a codec the player has not made.
  expectRefused(with(good, nth(rs, 0x09, 0, 1).at + 8, std::uint32_t(2)),
                "a frame for node 1, which is not a ready stream");
  // Seek tables: where NODE_ADDED points, and what their entries point at.
  const Record& table = nth(rs, 0x0E, 0, 1);
  expectRefused(with(good, table.at + 28 + 20 + 12, std::uint64_t(24)), "seek table entry 1");
  expectRefused(with(good, table.at + 28 + 12, std::uint64_t(24)),
                "seek table entry 0 is not empty");
  expectRefused(with(good, table.at + 28 + 3 * 20, std::uint64_t(1)),
                "seek table entry 3: its timestamp goes back");
  expectRefused(with(good, added.at + added.fieldsSize - 8, std::uint64_t(24)),
                "is not its seek table");
  // Cut anywhere: the END record, a frame, the header.
  expectRefused(good.substr(0, good.size() - 28), "cut short (no END record)");
  expectRefused(good.substr(0, frame1.at + 100), "runs past the end of the file");
  expectRefused(good.substr(0, 40), "cut short");
  // The good one still passes (nothing above changed it).
  EXPECT_EQ(checkOniRecording(good, "x.oni").size(), 2u);
}

TEST(OniCheck, CodecsFramesAreWalkedTokenByToken) {
  auto expectBad = [](const OniStreamLayout& s, const std::string& payload,
                      const std::string& needle) {
    try {
      checkOniFrame(s, payload, "f");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto bytes = [](std::initializer_list<int> v) {
    std::string s;
    for (int b : v) s.push_back(char(b));
    return s;
  };
  // 16z, 8 pixels: a first value (1000), two 4-bit deltas, a delta then a
  // delta byte, a full big-endian value, a repeat of 2.
  const OniStreamLayout z = stream(2, "16zP", 4, 2, 16);
  const std::string z8 = bytes({0xE8, 0x03, 0x66, 0x6F, 0xC0, 0xFF, 0x03, 0xE8, 0xE1});
  EXPECT_NO_THROW(checkOniFrame(z, z8, "f"));
  expectBad(z, z8 + bytes({0xE1}), "more than the 8 pixels");
  expectBad(z, z8.substr(0, z8.size() - 1), "16z frame: 6 pixels, the frame has 8");
  expectBad(z, z8.substr(0, 6), "cut short");  // 0xFF without its value
  expectBad(z, z8.substr(0, 1), "no first value");
  EXPECT_NO_THROW(
      checkOniFrame(z, bytes({0xE8, 0x03, 0x6D, 0x66, 0x66, 0xE0, 0xFF, 0x80, 0x6D}), "f"));
  // 16zT: a table of 3 depths, values that index it.
  const OniStreamLayout t = stream(2, "16zT", 5, 1, 10);
  const std::string table = bytes({3, 0, 0xF4, 0x01, 0xE8, 0x03, 0xDC, 0x05, 0, 0});
  EXPECT_NO_THROW(checkOniFrame(t, table + bytes({0x5D, 0x5D, 0xE1}), "f"));
  expectBad(t, table + bytes({0x5D, 0x5D, 0x5D, 0x6D}), "indexes entry 3 of a table of 3");
  expectBad(t, bytes({200, 0, 1, 2}), "a table of 200 entries");
  // 8z: a first byte, a repeat of 6, a delta.
  const OniStreamLayout e = stream(3, "Im8z", 8, 1, 8);
  EXPECT_NO_THROW(checkOniFrame(e, bytes({100, 0xE3, 0x6D}), "f"));
  expectBad(e, bytes({100, 0xE3, 0x6D, 0xEF}), "more than the 8 bytes");
  expectBad(e, bytes({100, 0xF1}), "cut short");
  expectBad(e, bytes({100, 0xE1}), "8z frame: 3 bytes, the frame has 8");
  // Uncompressed: its size.
  const OniStreamLayout n = stream(2, "NONE", 4, 2, 16);
  EXPECT_NO_THROW(checkOniFrame(n, std::string(16, '\0'), "f"));
  expectBad(n, std::string(15, '\0'), "an uncompressed frame of 15 bytes; 4x2 has 16");
  // JPEG: a real one (OpenCV's encoder) of the stream's size passes; another
  // size, a cut one, a segment length past the end, no SOI do not.
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", cv::Mat(8, 16, CV_8UC3, cv::Scalar(10, 200, 30)), jpg);
  const std::string j(jpg.begin(), jpg.end());
  const OniStreamLayout g = stream(3, "JPEG", 16, 8, 0);
  EXPECT_NO_THROW(checkOniFrame(g, j, "f"));
  OniStreamLayout g9 = g;
  g9.height = 9;
  expectBad(g9, j, "JPEG frame: 16x8, the stream is 16x9");
  expectBad(g, j.substr(0, j.size() / 2), "JPEG frame");
  expectBad(g, with(j, 4, std::uint16_t(0xFFFF)), "past its end");
  expectBad(g, "\x12\x34" + j.substr(2), "no SOI marker");
  expectBad(g, j.substr(0, j.size() - 2), "no EOI");
}

// The same walks decode: the values the tokens say, in order.
TEST(OniCheck, FramesDecodeToTheValuesTheirTokensSay) {
  auto bytes = [](std::initializer_list<int> v) {
    std::string s;
    for (int b : v) s.push_back(char(b));
    return s;
  };
  auto u16 = [](const std::vector<std::uint8_t>& b) {
    std::vector<int> v;
    for (std::size_t i = 0; i + 1 < b.size(); i += 2) v.push_back(b[i] | b[i + 1] << 8);
    return v;
  };
  // 1000; 4-bit deltas 0, 0; delta +1 (1000 - 1 = 999) then delta byte 192 + 3
  // (999 - 3 = 996); full 0x03E8; repeat twice.
  EXPECT_EQ(u16(openni2::decodeOniFrame(
                stream(2, "16zP", 4, 2, 16),
                bytes({0xE8, 0x03, 0x66, 0x7F, 0xC3, 0xFF, 0x03, 0xE8, 0xE1}), "f")),
            (std::vector<int>{1000, 1000, 1000, 999, 996, 1000, 1000, 1000}));
  // Indices 0, 1, 2, 2, 2 into the table 500, 1000, 1500.
  EXPECT_EQ(u16(openni2::decodeOniFrame(
                stream(2, "16zT", 5, 1, 10),
                bytes({3, 0, 0xF4, 0x01, 0xE8, 0x03, 0xDC, 0x05, 0, 0, 0x5D, 0x5D, 0xE1}), "f")),
            (std::vector<int>{500, 1000, 1500, 1500, 1500}));
  // 8z: 100, repeated twice; 0xF6 0x4F: full 0x64 (100), then a full byte
  // 0x20; delta -1 (0x20 + 1).
  EXPECT_EQ(openni2::decodeOniFrame(stream(3, "Im8z", 2, 1, 6),
                                    bytes({100, 0xE1, 0xF6, 0x4F, 0x20, 0x7D}), "f"),
            (std::vector<std::uint8_t>{100, 100, 100, 100, 0x20, 0x20 - 1}));
  // JPEG: OpenCV's decoding of it, as R, G, B.
  std::vector<unsigned char> jpg;
  cv::Mat bgr(8, 16, CV_8UC3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x)
      bgr.at<cv::Vec3b>(y, x) = {std::uint8_t(10 * x), 90, std::uint8_t(30 * y)};
  cv::imencode(".jpg", bgr, jpg);
  const auto rgb = openni2::decodeOniFrame(stream(3, "JPEG", 16, 8, 0),
                                           std::string(jpg.begin(), jpg.end()), "f");
  const cv::Mat back = cv::imdecode(jpg, cv::IMREAD_COLOR);
  ASSERT_EQ(rgb.size(), 16u * 8 * 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(rgb[std::size_t((y * 16 + x) * 3 + k)], back.at<cv::Vec3b>(y, x)[2 - k]);
  EXPECT_THROW(openni2::decodeOniFrame(stream(3, "Im8z", 2, 1, 6), bytes({100, 0xEF}), "f"),
               DataError);
}

// A damaged compressed frame: the check refuses the file when it walks the
// frames (what the player needs); our reader, which walks each frame as it
// decodes it, opens the file and refuses that frame when it is read.
TEST(OniCheck, ADamagedCompressedFrameIsRefusedWhenWalkedOrRead) {
  TempDir tmp;
  std::string b = writtenRecording(tmp.path, false, 3, openni2::DepthCodec::Z16Table);
  const auto rs = records(b);
  const Record& frame1 = nth(rs, 0x0A, 1, 1);
  b[frame1.at + frame1.fieldsSize + frame1.payloadSize - 1] = char(0xEF);  // 30 pixels too many
  expectRefused(b, "16z frame: more than the 768 pixels of the frame");
  { std::ofstream(tmp.path / "bad.oni", std::ios::binary) << b; }
  EXPECT_THROW(checkOniRecording(tmp.path / "bad.oni"), DataError);
  EXPECT_EQ(checkOniRecording(tmp.path / "bad.oni", openni2::OniFrames::WhenRead).size(), 1u);
  openni2::OniFileSource src(tmp.path / "bad.oni");
  EXPECT_TRUE(src.next().has_value());
  try {
    src.next();
    ADD_FAILURE() << "read a damaged frame";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.oni: frame 1: 16z frame: more than"), std::string::npos) << what;
  }
}
