// OpenNI2: .oni files written in OpenNI2's format and played back through
// OpenNI2's own player come back pixel for pixel.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include "adhuc/sources/open.hpp"
#include "adhuc/sources/openni2.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {

CameraIntrinsics smallCamera() {
  CameraIntrinsics c;  // 640x480 at 30 Hz, f = 525
  return c;
}

// Frames whose depth is whole millimetres (what an .oni stores) and random color.
std::vector<RgbdFrame> makeFrames(int n, bool color, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<RgbdFrame> frames;
  const CameraIntrinsics cam = smallCamera();
  for (int i = 0; i < n; ++i) {
    RgbdFrame f;
    f.index = i;
    f.camera = cam;
    f.depthM = Image<float>(cam.width, cam.height);
    for (auto& z : f.depthM.pixels())
      z = rng() % 5 == 0 ? 0.0f : float(double(500 + rng() % 7500) * 0.001);
    if (color) {
      f.color = Image<Rgb8>(cam.width, cam.height);
      for (auto& p : f.color.pixels())
        p = {std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

void writeOni(const fs::path& p, const std::vector<RgbdFrame>& frames, bool color) {
  openni2::OniWriter w(p, smallCamera(), color);
  for (const auto& f : frames) w.write(f);
  w.close();
}

// What OpenNI2's player gives for a file, read in a child process that ends
// without closing the player: the player crashes now and then in its own
// thread when it is closed under load (docs/formats.md), which is OpenNI2's
// shutdown and not what is compared here. A crash or an error while it reads
// still fails the test. A player that has not finished within
// kPlayerLimit (6 frames take it 0.2 s at its real-time pace; under ASan on
// a loaded machine, seconds) is stopped and reported as hung: once in a clang
// ASan tree it never returned, alone on an idle machine
// (docs/experiments/2026-12-21-one-sanitizer-tree.md).
constexpr auto kPlayerLimit = std::chrono::seconds(60);

struct PlayerRun {
  CameraIntrinsics camera;
  std::int64_t frameCount = 0;
  std::vector<RgbdFrame> frames;
  bool hung = false;
};

// Each thread of process `pid`: its name, state and the kernel function it
// waits in (for the report of a hung player).
std::string threadsOf(pid_t pid) {
  std::string out;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream stat(t.path() / "stat"), wchan(t.path() / "wchan");
    std::string s, w;
    std::getline(stat, s);
    std::getline(wchan, w);
    const auto close = s.rfind(')');
    out += "\n  thread " + t.path().filename().string() + " " + s.substr(0, close + 1) + " " +
           (close + 2 < s.size() ? s.substr(close + 2, 1) : "?") + " in " + (w.empty() ? "-" : w);
  }
  return out;
}

// Waits for the child `pid` at most kPlayerLimit. Hung: the child is
// killed and its threads are printed.
enum class PlayerEnd { ended, hung, lost };
PlayerEnd waitForPlayer(pid_t pid, int& status) {
  const auto deadline = std::chrono::steady_clock::now() + kPlayerLimit;
  while (std::chrono::steady_clock::now() < deadline) {
    const pid_t got = ::waitpid(pid, &status, WNOHANG);
    if (got == pid) return PlayerEnd::ended;
    if (got < 0) return PlayerEnd::lost;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::fprintf(stderr, "OpenNI2's player (process %d) did not finish within %lld s:%s\n", int(pid),
               static_cast<long long>(kPlayerLimit.count()), threadsOf(pid).c_str());
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return PlayerEnd::hung;
}

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T get(std::istream& i) {
  T v{};
  i.read(reinterpret_cast<char*>(&v), sizeof v);
  return v;
}

PlayerRun playInChildProcess(const fs::path& p, const fs::path& dump) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 0;
    try {
      // Never destroyed: the process ends with it open.
      auto& player = *new openni2::OpenNi2Source(p.string());
      std::ofstream o(dump, std::ios::binary);
      const CameraIntrinsics& c = player.camera();
      put(o, c.width), put(o, c.height), put(o, c.fps), put(o, c.fx), put(o, c.fy);
      put(o, c.cx), put(o, c.cy), put(o, c.depthScale), put(o, player.frameCount());
      while (auto f = player.next()) {
        put(o, f->index), put(o, f->timestampS), put(o, f->depthM.width());
        put(o, f->depthM.height()), put(o, f->color.width()), put(o, f->color.height());
        o.write(reinterpret_cast<const char*>(f->depthM.data()),
                std::streamsize(f->depthM.sizeBytes()));
        o.write(reinterpret_cast<const char*>(f->color.data()),
                std::streamsize(f->color.sizeBytes()));
      }
      o.close();
      code = o ? 0 : 3;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "player: %s\n", e.what());
      code = 2;
    }
    std::fflush(stderr);
    ::_exit(code);  // no destructors, no exit handlers
  }
  PlayerRun run;
  int status = 0;
  const PlayerEnd end = pid < 0 ? PlayerEnd::lost : waitForPlayer(pid, status);
  if (end == PlayerEnd::lost) {
    ADD_FAILURE() << "could not run the player in a child process";
    return run;
  }
  if (end == PlayerEnd::hung) {
    run.hung = true;
    return run;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ADD_FAILURE() << "the player's process "
                  << (WIFSIGNALED(status) ? "was killed by signal " : "exited with ")
                  << (WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status))
                  << " while reading " << p;
    return run;
  }
  std::ifstream i(dump, std::ios::binary);
  CameraIntrinsics& c = run.camera;
  c.width = get<int>(i), c.height = get<int>(i), c.fps = get<double>(i), c.fx = get<double>(i);
  c.fy = get<double>(i), c.cx = get<double>(i), c.cy = get<double>(i),
  c.depthScale = get<double>(i);
  run.frameCount = get<std::int64_t>(i);
  while (i.peek() != std::char_traits<char>::eof()) {
    RgbdFrame f;
    f.index = get<std::int64_t>(i);
    f.timestampS = get<double>(i);
    const int dw = get<int>(i), dh = get<int>(i), cw = get<int>(i), ch = get<int>(i);
    f.depthM = Image<float>(dw, dh);
    i.read(reinterpret_cast<char*>(f.depthM.data()), std::streamsize(f.depthM.sizeBytes()));
    if (cw > 0 && ch > 0) {
      f.color = Image<Rgb8>(cw, ch);
      i.read(reinterpret_cast<char*>(f.color.data()), std::streamsize(f.color.sizeBytes()));
    }
    if (!i) {
      ADD_FAILURE() << "the player's frames came back truncated";
      break;
    }
    run.frames.push_back(std::move(f));
  }
  return run;
}

// Our reader (OniFileSource, what adhuc opens .oni files with) against
// OpenNI2's player on the same file: the same camera, frames, timestamps,
// depth and color, to the bit.
void expectOurReaderIsThePlayer(const fs::path& p) {
  PlayerRun player = playInChildProcess(p, p.string() + ".player");
  // A hung player is OpenNI2's thread, not this reader: it plays once more,
  // and a second hang fails the test.
  if (player.hung) player = playInChildProcess(p, p.string() + ".player");
  ASSERT_FALSE(player.hung) << "OpenNI2's player hung twice on " << p;
  openni2::OniFileSource ours(p);
  EXPECT_EQ(ours.frameCount(), player.frameCount);
  const CameraIntrinsics a = ours.camera(), b = player.camera;
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.depthScale, b.depthScale);
  int n = 0;
  for (const RgbdFrame& x : player.frames) {
    const auto y = ours.next();
    ASSERT_TRUE(y.has_value()) << "frame " << n;
    EXPECT_EQ(y->index, x.index);
    EXPECT_EQ(y->timestampS, x.timestampS);
    ASSERT_EQ(y->hasColor(), x.hasColor());
    ASSERT_TRUE(std::ranges::equal(y->depthM.pixels(), x.depthM.pixels())) << "frame " << n;
    if (x.hasColor()) {
      ASSERT_TRUE(std::ranges::equal(y->color.pixels(), x.color.pixels())) << "frame " << n;
    }
    ++n;
  }
  EXPECT_FALSE(ours.next().has_value());
  EXPECT_EQ(n, player.frameCount);
}

}  // namespace

TEST(OpenNi2, WrittenRecordingPlaysBackIdenticallyThroughOpenNi2) {
  TempDir tmp;
  const auto frames = makeFrames(6, true, 1);
  writeOni(tmp.path / "a.oni", frames, true);
  expectOurReaderIsThePlayer(tmp.path / "a.oni");
  // What they both give is what was written.
  openni2::OniFileSource src(tmp.path / "a.oni");
  EXPECT_EQ(src.frameCount(), 6);
  EXPECT_EQ(src.camera().width, 640);
  EXPECT_EQ(src.camera().height, 480);
  EXPECT_EQ(src.camera().fps, 30.0);
  EXPECT_NEAR(src.camera().fx, 525.0, 0.01);  // through the field of view, stored as float
  EXPECT_NEAR(src.camera().fy, 525.0, 0.01);
  for (int i = 0; i < 6; ++i) {
    const auto f = src.next();
    ASSERT_TRUE(f.has_value()) << i;
    EXPECT_EQ(f->index, i);
    EXPECT_NEAR(f->timestampS, i / 30.0, 1e-6);
    ASSERT_TRUE(f->hasColor());
    for (std::size_t k = 0; k < f->depthM.pixelCount(); ++k)
      ASSERT_EQ(f->depthM.data()[k], frames[std::size_t(i)].depthM.data()[k])
          << "frame " << i << " pixel " << k;
    for (std::size_t k = 0; k < f->color.pixelCount(); ++k)
      ASSERT_EQ(f->color.data()[k], frames[std::size_t(i)].color.data()[k])
          << "frame " << i << " pixel " << k;
  }
  EXPECT_FALSE(src.next().has_value());
}

// Depth as the recorder stores it by default (16zT) and as 16z: our reader
// gives back every millimetre of both (the 16z walk checkOniRecording makes).
// OpenNI2's own player gave back the same for 16zT when this was written
// (docs/formats.md); it is not played here because the player, when a frame
// is missed under load, seeks, and its seek fails on such files (CI's ASan
// run, 2026-12-14: "cannot seek to the depth frame"). The depths
// mix smooth surfaces (4-bit deltas), steps (delta bytes), jumps and holes
// (full values).
TEST(OpenNi2, CompressedDepthReadsBackExactly) {
  TempDir tmp;
  std::mt19937 rng(9);
  std::vector<RgbdFrame> frames = makeFrames(3, true, 3);
  for (auto& f : frames)
    for (int y = 0; y < f.depthM.height(); ++y)
      for (int x = 0; x < f.depthM.width(); ++x) {
        const int r = int(rng() % 20);
        const int mm = r == 0   ? 0
                       : r == 1 ? 500 + int(rng() % 7500)
                       : r == 2 ? 1500 + (3 * x + y) % 700 + int(rng() % 100)
                                : 1500 + (3 * x + y) % 700 + int(rng() % 13) - 6;
        f.depthM.at(x, y) = float(double(mm) * 0.001);
      }
  for (const auto codec : {openni2::DepthCodec::Z16Table, openni2::DepthCodec::Z16}) {
    const bool table = codec == openni2::DepthCodec::Z16Table;
    SCOPED_TRACE(table ? "16zT" : "16z");
    const fs::path p = tmp.path / (table ? "t.oni" : "z.oni");
    {
      openni2::OniWriter w(p, smallCamera(), table, codec);
      for (const auto& f : frames) w.write(f);
      w.close();
    }
    const auto layout = openni2::checkOniRecording(p);
    ASSERT_EQ(layout.size(), table ? 2u : 1u);
    EXPECT_EQ(layout[0].codec, table ? "16zT" : "16zP");
    EXPECT_LT(fs::file_size(p), 640u * 480 * (table ? 5 : 2) * 3) << "compressed";
    openni2::OniFileSource src(p);
    ASSERT_EQ(src.frameCount(), 3);
    for (int i = 0; i < 3; ++i) {
      const auto f = src.next();
      ASSERT_TRUE(f.has_value()) << i;
      for (std::size_t k = 0; k < f->depthM.pixelCount(); ++k)
        ASSERT_EQ(f->depthM.data()[k], frames[std::size_t(i)].depthM.data()[k])
            << "frame " << i << " pixel " << k;
    }
  }
}

TEST(OpenNi2, DepthOnlyRecording) {
  TempDir tmp;
  const auto frames = makeFrames(3, false, 2);
  writeOni(tmp.path / "d.oni", frames, false);
  openni2::OniFileSource src(tmp.path / "d.oni");
  EXPECT_EQ(src.frameCount(), 3);
  const auto f = src.next();
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->hasColor());
  for (std::size_t k = 0; k < f->depthM.pixelCount(); ++k)
    ASSERT_EQ(f->depthM.data()[k], frames[0].depthM.data()[k]);
}

// A .oni named on the command line is read by our reader, every frame; a
// file the check refuses is refused by it too, naming the file.
TEST(OpenNi2, OurReaderIsWhatAdhucOpensAndRefusesWhatTheCheckRefuses) {
  TempDir tmp;
  writeOni(tmp.path / "r.oni", makeFrames(30, true, 8), true);
  const auto sequences = openSequences((tmp.path / "r.oni").string());
  ASSERT_EQ(sequences.size(), 1u);
  const auto src = sequences[0].open();
  EXPECT_NE(dynamic_cast<openni2::OniFileSource*>(src.get()), nullptr);
  int n = 0;
  while (src->next()) ++n;
  EXPECT_EQ(n, 30);
  { std::ofstream(tmp.path / "bad.oni") << "NI10 but nothing else"; }
  try {
    openni2::OniFileSource bad(tmp.path / "bad.oni");
    FAIL() << "read a file that is not a recording";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.oni"), std::string::npos) << e.what();
  }
}

TEST(OpenNi2, AnUnclosedWriterLeavesNoFileAndReplacesNone) {
  TempDir tmp;
  const fs::path p = tmp.path / "keep.oni";
  { std::ofstream(p) << "previous"; }
  {
    openni2::OniWriter w(p, smallCamera(), false);
    w.write(makeFrames(1, false, 3)[0]);
  }
  std::ifstream in(p);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "previous");
  for (const auto& e : fs::directory_iterator(tmp.path)) EXPECT_EQ(e.path().filename(), "keep.oni");
}

TEST(OpenNi2, BadFilesAndMissingDevicesAreClearErrors) {
  TempDir tmp;
  { std::ofstream(tmp.path / "text.oni") << "not a recording"; }
  EXPECT_THROW(openni2::OpenNi2Source((tmp.path / "text.oni").string()), DataError);
  EXPECT_THROW(openni2::OpenNi2Source((tmp.path / "absent.oni").string()), DataError);
  try {
    openni2::OpenNi2Source("device:no-such-device-uri");
    FAIL() << "opened a device that does not exist";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no OpenNI2 device could be opened"), std::string::npos)
        << e.what();
  }
}

// The structure check (checkOniRecording) refuses a cut file before OpenNI2
// sees it: an error naming the file, never a hang.
TEST(OpenNi2, TruncatedRecordingIsAnErrorNamingTheFile) {
  TempDir tmp;
  const fs::path p = tmp.path / "cut.oni";
  writeOni(p, makeFrames(4, false, 4), false);
  fs::resize_file(p, fs::file_size(p) * 6 / 10);  // cut inside frame 2
  try {
    openni2::OpenNi2Source src(p.string());
    int n = 0;
    while (src.next()) ++n;
    FAIL() << "a truncated recording played to its end (" << n << " frames)";
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    EXPECT_NE(m.find("runs past the end of the file"), std::string::npos) << m;
    EXPECT_NE(m.find("truncated?"), std::string::npos) << m;
  }
}
