// PCL sources on real recordings (golden), our PCD reader against PCL's, and
// malformed clouds.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "adhuc/sources/pcd_sequence.hpp"
#include "file_bytes.hpp"
#include "shared_data.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every value our reader gives equals PCL's reading of the same file, bit for
// bit (NaN included): x, y, z, and the color when the point type has one.
template <class Point>
void expectSameAsPcl(const fs::path& file) {
  SCOPED_TRACE(file.string());
  pcl::PointCloud<Point> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(file.string(), ref), 0);
  const pcd::PcdCloud ours = pcd::readPcdCloud(file);
  ASSERT_EQ(ours.width, int(ref.width));
  ASSERT_EQ(ours.height, int(ref.height));
  ASSERT_EQ(ours.z.size(), ref.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Point& p = ref[i];
    bool same = sameBits(ours.x[i], p.x) && sameBits(ours.y[i], p.y) && sameBits(ours.z[i], p.z);
    if constexpr (requires { p.r; }) {
      same = same && ours.color.size() == ref.size() && ours.color[i] == Rgb8{p.r, p.g, p.b};
    } else {
      EXPECT_TRUE(ours.color.empty());
    }
    differ += !same;
  }
  EXPECT_EQ(differ, 0u);
}

// A cloud with every kind of value a sensor file holds: NaN (no return),
// negative and tiny coordinates, and colors whose packed bits are NaN as a
// float (alpha 255 with any color: why PCL writes "rgb" as an integer).
template <class Point>
pcl::PointCloud<Point> awkwardCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-5.0f, 5.0f);
  pcl::PointCloud<Point> c(37, 23);
  for (std::size_t i = 0; i < c.size(); ++i) {
    Point& p = c[i];
    p.x = coord(rng), p.y = coord(rng), p.z = std::abs(coord(rng));
    if (i % 7 == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
    if (i % 11 == 0) p.x = 1e-30f, p.y = -0.0f;
    if constexpr (requires { p.r; }) {
      p.r = std::uint8_t(rng()), p.g = std::uint8_t(rng()), p.b = std::uint8_t(rng());
      if constexpr (requires { p.a; }) p.a = i % 2 ? 255 : std::uint8_t(rng());
    }
  }
  return c;
}
}  // namespace

TEST(PcdReader, ReadsTheSharedCloudsAsPclDoes) {
  ADHUC_REQUIRE_SHARED_DATA("pcl/five_people.pcd");
  expectSameAsPcl<pcl::PointXYZRGBA>(sharedData("pcl/five_people.pcd"));
  expectSameAsPcl<pcl::PointXYZ>(sharedData("pcl/person.pcd"));
}

TEST(PcdReader, ReadsEveryEncodingPclWritesAsPclDoes) {
  TempDir tmp;
  pcl::PCDWriter writer;
  auto each = [&]<class Point>(const char* name, Point) {
    const auto cloud = awkwardCloud<Point>(7);
    const fs::path ascii = tmp.path / (std::string(name) + "_ascii.pcd"),
                   binary = tmp.path / (std::string(name) + "_binary.pcd"),
                   packed = tmp.path / (std::string(name) + "_compressed.pcd");
    ASSERT_EQ(writer.writeASCII(ascii.string(), cloud), 0);
    ASSERT_EQ(writer.writeBinary(binary.string(), cloud), 0);
    ASSERT_EQ(writer.writeBinaryCompressed(packed.string(), cloud), 0);
    for (const fs::path& f : {ascii, binary, packed}) expectSameAsPcl<Point>(f);
    // Binary encodings hold the very floats written.
    const pcd::PcdCloud back = pcd::readPcdCloud(binary);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      differ += !sameBits(back.x[i], cloud[i].x) || !sameBits(back.z[i], cloud[i].z);
    EXPECT_EQ(differ, 0u) << name;
  };
  each("xyz", pcl::PointXYZ{});
  each("xyzrgb", pcl::PointXYZRGB{});    // "rgb", TYPE F
  each("xyzrgba", pcl::PointXYZRGBA{});  // "rgba", TYPE U
}

TEST(PcdReader, BadHeadersAndDamagedDataAreErrorsSayingWhat) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
      "POINTS 4\n";
  const std::string points = "1 2 3\n4 5 6\n7 8 9\n1 1 1\n";
  ASSERT_EQ(pcd::parsePcd(head + "DATA ascii\n" + points, "ok.pcd").z[2], 9.0f);
  const std::pair<std::string, const char*> cases[] = {
      {"FIELDS x y z\n" + head + "DATA ascii\n" + points, "FIELDS given twice"},
      {head + "DATA ascii\n1 2 3\n4 5 6\n", "ascii data has 2 points, POINTS says 4"},
      {head + "DATA ascii\n1 2 3\n4 5\n7 8 9\n1 1 1\n", "point 1 has 2 values"},
      {head + "DATA ascii\n1 2 3\n4 five 6\n7 8 9\n1 1 1\n", "\"five\" is not a value of y"},
      {head + "DATA binary\n" + std::string(47, '\0'), "binary data shorter"},
      {head + "DATA binary_compressed\n" + std::string("\x02\0\0\0\x30\0\0\0\xe0\x10", 10),
       "LZF stream"},
      {head + "DATA binary_compressed\n" + std::string("\x02\0\0\0\x31\0\0\0\x01\x10", 10),
       "unpacks to 49 bytes, POINTS need 48"},
      {head + "DATA lzma\n", "DATA lzma is not"},
      // Headers promising more than the bytes can hold are refused before
      // anything is allocated for them.
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10000\nHEIGHT 1000\nDATA ascii\n1 2 3\n",
       "cannot hold 10000000 points"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10000\nHEIGHT 10000\nDATA binary\n",
       "1200000000 bytes, more than 1 GiB"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100\nHEIGHT 100\nDATA binary_compressed\n" +
           std::string("\x02\0\0\0\xc0\xd4\x01\0\x01\x10", 10),
       "a compressed block of 2 bytes cannot unpack to 120000"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "TYPE \"Q\""},
      {"FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n", "SIZE of z"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9999999999\nHEIGHT 9\nDATA binary\n",
       "WIDTH x HEIGHT out of range"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n", "header ends before DATA"},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nCOLOR 3\nDATA ascii\n",
       "unknown header line \"COLOR 3\""},
      {"FIELDS x y z\nSIZE 4 4 4\nTYPE F F U\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "field z is not one float per point"},
      {"FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2\n", "field z missing"},
      {"FIELDS x y z rgb\nSIZE 4 4 4 2\nTYPE F F F U\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3 4\n",
       "field rgb is not 4 packed bytes"}};
  for (const auto& [bytes, expect] : cases) {
    SCOPED_TRACE(bytes.substr(0, 60));
    try {
      pcd::parsePcd(bytes, "bad.pcd");
      ADD_FAILURE() << "accepted";
    } catch (const DataError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("bad.pcd: ", 0), 0u) << m;
      EXPECT_NE(m.find(expect), std::string::npos) << m;
    }
  }
}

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
  const std::string good = fileBytes(sharedData("pcl/person.pcd"));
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

// A cloud whose points are finite but cannot give the camera's intrinsics
// (here every point on the optical axis) is told apart from one with too
// few points: each message says which.
TEST(PcdReader, PointsThatCannotGiveIntrinsicsAreNamedAsSuch) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("adhuc_pcd_intrinsics_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, int w, int h) {
    std::ofstream out(dir / name);
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << w
        << "\nHEIGHT " << h << "\nPOINTS " << w * h << "\nDATA ascii\n";
    for (int i = 0; i < w * h; ++i) out << "0 0 1.5\n";
    return dir / name;
  };
  const std::pair<std::filesystem::path, std::string> cases[] = {
      {write("on_axis.pcd", 20, 20), "its 400 finite points do not fit a pinhole camera along x"},
      {write("few.pcd", 10, 5),
       "50 finite points with z > 0; recovering the camera intrinsics "
       "needs at least 100"}};
  for (const auto& [file, expect] : cases) {
    SCOPED_TRACE(file.string());
    try {
      pcd::readOrganizedPcd(file);
      ADD_FAILURE() << "accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}
