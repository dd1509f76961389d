// OpenNI2: .oni files written in OpenNI2's format and played back through
// OpenNI2's own player come back pixel for pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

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

}  // namespace

TEST(OpenNi2, WrittenRecordingPlaysBackIdenticallyThroughOpenNi2) {
  TempDir tmp;
  const auto frames = makeFrames(6, true, 1);
  writeOni(tmp.path / "a.oni", frames, true);
  openni2::OpenNi2Source src((tmp.path / "a.oni").string());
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

TEST(OpenNi2, DepthOnlyRecording) {
  TempDir tmp;
  const auto frames = makeFrames(3, false, 2);
  writeOni(tmp.path / "d.oni", frames, false);
  openni2::OpenNi2Source src((tmp.path / "d.oni").string());
  EXPECT_EQ(src.frameCount(), 3);
  const auto f = src.next();
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->hasColor());
  for (std::size_t k = 0; k < f->depthM.pixelCount(); ++k)
    ASSERT_EQ(f->depthM.data()[k], frames[0].depthM.data()[k]);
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

// OpenNI2 reads the seek table at the end when it opens a file, so a cut file
// is refused at once; either way: an error naming the file, never a hang.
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
    EXPECT_NE(m.find("cannot play"), std::string::npos) << m;
  }
}
