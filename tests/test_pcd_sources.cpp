// PCL sources on real recordings (golden), and malformed clouds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "adhuc/sources/pcd_sequence.hpp"
#include "shared_data.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {
std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST(PcdSource, FivePeopleIsAnOrganized640x480KinectFrame) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  const pcd::CloudFrame c = pcd::readOrganizedPcd(sharedData("pcl/five_people.pcd"));
  EXPECT_EQ(c.frame.depthM.width(), 640);
  EXPECT_EQ(c.frame.depthM.height(), 480);
  EXPECT_EQ(c.finitePoints, 239075u);  // ../shared/data/README.md
  EXPECT_TRUE(c.frame.hasColor());
  float zmin = 1e9f, zmax = 0;
  for (float z : c.frame.depthM.pixels())
    if (z > 0) zmin = std::min(zmin, z), zmax = std::max(zmax, z);
  EXPECT_NEAR(zmin, 1.76, 0.01);
  EXPECT_NEAR(zmax, 9.76, 0.01);
  // A Kinect's intrinsics come back from its own points.
  EXPECT_TRUE(c.intrinsicsEstimated);
  EXPECT_NEAR(c.frame.camera.fx, 525.0, 10.0);
  EXPECT_NEAR(c.frame.camera.fy, 525.0, 10.0);
  EXPECT_NEAR(c.frame.camera.cx, 319.5, 5.0);
  EXPECT_NEAR(c.frame.camera.cy, 239.5, 5.0);
}

TEST(PcdSource, XyzOnlyCloudIsDepthOnly) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/person.pcd");
  const pcd::CloudFrame c = pcd::readOrganizedPcd(sharedData("pcl/person.pcd"));
  EXPECT_EQ(c.frame.depthM.width(), 640);
  EXPECT_EQ(c.frame.depthM.height(), 480);
  EXPECT_FALSE(c.frame.hasColor());
  EXPECT_GT(c.finitePoints, 10000u);
}

TEST(PcdSource, SequenceOfPcdFilesInNameOrder) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  TempDir tmp;
  fs::copy_file(sharedData("pcl/five_people.pcd"), tmp.path / "b.pcd");
  fs::copy_file(sharedData("pcl/five_people.pcd"), tmp.path / "a.pcd");
  pcd::PcdSequenceSource src(tmp.path);
  EXPECT_EQ(src.frameCount(), 2u);
  int n = 0;
  while (auto f = src.next()) {
    EXPECT_EQ(f->index, n++);
    EXPECT_EQ(f->camera, src.camera());
  }
  EXPECT_EQ(n, 2);
}

TEST(GrabberSource, TiffAndPclzfRecordingsGiveTheSameFrames) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/grabber_sequences");
  pcd::GrabberSequenceSource tiff(sharedData("pcl/grabber_sequences/tiff"));
  pcd::GrabberSequenceSource lzf(sharedData("pcl/grabber_sequences/pclzf"));
  ASSERT_EQ(tiff.frameCount(), 3u);
  ASSERT_EQ(lzf.frameCount(), 3u);
  EXPECT_EQ(lzf.camera().fx, 525.0);
  EXPECT_EQ(lzf.camera().cx, 320.0);
  EXPECT_EQ(tiff.camera().width, 640);
  for (int i = 0; i < 3; ++i) {
    const auto a = tiff.next(), b = lzf.next();
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->depthM.pixelCount(), b->depthM.pixelCount());
    std::size_t valid = 0, same = 0;
    for (std::size_t k = 0; k < a->depthM.pixelCount(); ++k) {
      valid += a->depthM.data()[k] > 0;
      same += std::abs(a->depthM.data()[k] - b->depthM.data()[k]) < 1e-6f;
    }
    EXPECT_GT(valid, 100000u) << i;
    EXPECT_EQ(same, a->depthM.pixelCount()) << i;
    EXPECT_TRUE(a->hasColor() && b->hasColor());
  }
  EXPECT_FALSE(tiff.next().has_value());
}

TEST(PcdSource, MalformedCloudsAreErrorsNamingTheFile) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/person.pcd");
  TempDir tmp;
  const std::string good = readAll(sharedData("pcl/person.pcd"));
  auto variant = [&](const char* name, std::string text) {
    const fs::path p = tmp.path / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  };
  std::string wrongCount = good;
  wrongCount.replace(wrongCount.find("POINTS 307200"), 13, "POINTS 307199");
  std::string flat = good;
  flat.replace(flat.find("WIDTH 640\nHEIGHT 480"), 20, "WIDTH 307200\nHEIGHT 1");
  const std::pair<fs::path, const char*> cases[] = {
      {variant("wrong_count.pcd", wrongCount), "not a readable PCD file"},
      {variant("truncated.pcd", good.substr(0, good.size() / 2)), "not a readable PCD file"},
      {variant("garbage.pcd", "hello"), "not a readable PCD file"},
      {variant("unorganized.pcd", flat), "not organized"},
      {tmp.path / "absent.pcd", "missing"}};
  for (const auto& [path, expect] : cases) {
    SCOPED_TRACE(path.string());
    try {
      pcd::readOrganizedPcd(path);
      ADD_FAILURE() << "accepted";
    } catch (const DataError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path.string()), std::string::npos) << m;
      EXPECT_NE(m.find(expect), std::string::npos) << m;
    }
  }
}
