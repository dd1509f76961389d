// UTD-MHAD: the importer on the real files, and damaged files.
#include <gtest/gtest.h>
#include <matio.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "adhuc/sources/utd_mhad.hpp"
#include "shared_data.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace adhuc;

namespace {
const char* kDepth = "utd-mhad-a1-a13/Depth";

// readDepthMat(p) refuses p with a DataError naming it and saying `expect`.
void expectRefusedNaming(const fs::path& p, const std::string& expect) {
  try {
    utd::readDepthMat(p);
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    EXPECT_NE(m.find(expect), std::string::npos) << m;
  }
}
}  // namespace

TEST(UtdMhad, FileNamesAndActions) {
  const auto f = utd::parseFileName("a13_s8_t4_depth.mat");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->action, 13);
  EXPECT_EQ(f->subject, 8);
  EXPECT_EQ(f->trial, 4);
  for (const char* bad : {"a0_s1_t1_depth.mat", "a28_s1_t1_depth.mat", "a1_s9_t1_depth.mat",
                          "a1_s1_t1_inertial.mat", "a1_s1_t1_depth.mat.bak"})
    EXPECT_FALSE(utd::parseFileName(bad).has_value()) << bad;
  EXPECT_EQ(utd::actionName(1), "swipe_left");
  EXPECT_EQ(utd::actionName(4), "clap");
  EXPECT_EQ(utd::actionName(27), "squat");
}

TEST(UtdMhad, ReadsARealDepthFile) {
  ADHUC_REQUIRE_SHARED_DATA(kDepth);
  const auto frames = utd::readDepthMat(sharedData(kDepth) / "a1_s1_t1_depth.mat");
  ASSERT_GE(frames.size(), 41u);
  ASSERT_LE(frames.size(), 125u);
  EXPECT_EQ(frames[0].width(), 320);
  EXPECT_EQ(frames[0].height(), 240);
  // One person about 2.8 m away, background zeroed.
  const auto p = utd::personFromNonZero(frames[frames.size() / 2], utd::camera());
  ASSERT_TRUE(p.has_value());
  EXPECT_GT(p->center[2], 2.0);
  EXPECT_LT(p->center[2], 3.6);
  EXPECT_GT(p->box.height, 100);  // a standing adult fills much of the 240 rows
}

TEST(UtdMhad, PersonFromNonZeroPixels) {
  Image<std::uint16_t> d(320, 240, 0);
  EXPECT_FALSE(utd::personFromNonZero(d, utd::camera()).has_value());
  for (int y = 50; y < 60; ++y)
    for (int x = 100; x < 104; ++x) d.at(x, y) = 2000;
  const auto p = utd::personFromNonZero(d, utd::camera());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->box, (Rect{100, 50, 4, 10}));
  EXPECT_DOUBLE_EQ(p->center[2], 2.0);
  EXPECT_NEAR(p->center[0], (101.5 - 159.5) * 2.0 / utd::camera().fx, 1e-12);
}

TEST(UtdMhad, DamagedFilesAreErrorsNamingTheFile) {
  ADHUC_REQUIRE_SHARED_DATA(kDepth);
  TempDir tmp;
  const fs::path src = sharedData(kDepth) / "a1_s1_t1_depth.mat";
  const auto size = fs::file_size(src);
  std::string bytes(size, '\0');
  std::ifstream(src, std::ios::binary).read(bytes.data(), std::streamsize(size));
  struct Case {
    const char* name;
    std::string content;
    const char* expect;
  };
  for (const Case& c :
       {Case{"truncated.mat", bytes.substr(0, size / 2), "truncated"},
        Case{"header_only.mat", bytes.substr(0, 200), "truncated"},
        Case{"text.mat", std::string("not a mat file at all"), "not a MATLAB MAT file"},
        Case{"empty.mat", std::string(), "not a MATLAB MAT file"}}) {
    SCOPED_TRACE(c.name);
    const fs::path p = tmp.path / c.name;
    std::ofstream(p, std::ios::binary) << c.content;
    expectRefusedNaming(p, c.expect);
  }
  EXPECT_THROW(utd::readDepthMat(tmp.path / "absent.mat"), DataError);
}

namespace {

// A d_depth of 240 x 320 x 1 written by matio, of the class, type and flags given.
void writeMat(const fs::path& p, matio_classes cls, matio_types type, int flags) {
  std::size_t dims[3] = {240, 320, 1};
  const std::size_t n = 240 * 320;
  std::vector<std::uint16_t> u16(n, 2000), u16im(n, 7);
  std::vector<double> f64(n, 2000.0), f64im(n, 7.0);
  std::vector<std::uint8_t> u8(n, 1);
  void* re = type == MAT_T_UINT16   ? static_cast<void*>(u16.data())
             : type == MAT_T_DOUBLE ? static_cast<void*>(f64.data())
                                    : static_cast<void*>(u8.data());
  void* im = type == MAT_T_UINT16 ? static_cast<void*>(u16im.data()) : f64im.data();
  mat_complex_split_t z{re, im};
  mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  matvar_t* var = Mat_VarCreate("d_depth", cls, type, 3, dims,
                                (flags & MAT_F_COMPLEX) ? static_cast<void*>(&z) : re,
                                flags | MAT_F_DONT_COPY_DATA);
  ASSERT_NE(var, nullptr);
  ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(var);
  Mat_Close(mat);
}

}  // namespace

// A depth variable that is complex (its data would be matio's pair of
// pointers, read as numbers past their end: a heap over-read) or not numeric
// depth is refused, naming the file, before its data is read.
TEST(UtdMhad, ComplexOrLogicalDepthIsRefusedNamingTheFile) {
  TempDir tmp;
  struct Case {
    const char* name;
    matio_classes cls;
    matio_types type;
    int flags;
    const char* expect;
  };
  for (const Case& c :
       {Case{"complex_uint16.mat", MAT_C_UINT16, MAT_T_UINT16, MAT_F_COMPLEX, "d_depth: complex"},
        Case{"complex_double.mat", MAT_C_DOUBLE, MAT_T_DOUBLE, MAT_F_COMPLEX, "d_depth: complex"},
        Case{"logical.mat", MAT_C_UINT8, MAT_T_UINT8, MAT_F_LOGICAL, "expected uint16 depth"}}) {
    SCOPED_TRACE(c.name);
    const fs::path p = tmp.path / c.name;
    writeMat(p, c.cls, c.type, c.flags);
    expectRefusedNaming(p, c.expect);
  }
  // The same writer's real uint16 file is read.
  writeMat(tmp.path / "real.mat", MAT_C_UINT16, MAT_T_UINT16, 0);
  const auto frames = utd::readDepthMat(tmp.path / "real.mat");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].at(10, 10), 2000);
}

// Two file names for one recording (a1 and a01): refused naming both files,
// before anything is written.
TEST(UtdMhad, TwoFilesOfOneSequenceAreRefusedNamingBoth) {
  TempDir tmp;
  const fs::path folder = tmp.path / "Depth";
  fs::create_directories(folder);
  writeMat(folder / "a1_s1_t1_depth.mat", MAT_C_UINT16, MAT_T_UINT16, 0);
  writeMat(folder / "a01_s1_t1_depth.mat", MAT_C_UINT16, MAT_T_UINT16, 0);
  try {
    utd::importDataset(folder, tmp.path / "out");
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("a01_s1_t1_depth.mat"), std::string::npos) << what;
    EXPECT_NE(what.find("a1_s1_t1_depth.mat"), std::string::npos) << what;
    EXPECT_NE(what.find("action 1, subject 1, trial 1"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(tmp.path / "out"));
}

// The whole shared folder: 415 sequences, 13 classes, the standard split.
// About two minutes; labelled "long" (not run under the sanitizers).
TEST(UtdMhadLong, ImportOfTheSharedFilesGivesTheStandardDataset) {
  ADHUC_REQUIRE_SHARED_DATA(kDepth);
  TempDir tmp;
  const auto s = utd::importDataset(sharedData(kDepth), tmp.path / "utd");
  EXPECT_EQ(s.sequences, 415u);
  EXPECT_EQ(s.activities.size(), 13u);
  EXPECT_EQ(s.train, 207u);  // subjects 1, 3, 5, 7; a8_s1_t4 is missing from the source
  EXPECT_EQ(s.test, 208u);
  const auto summary = armi::check(tmp.path / "utd");
  EXPECT_EQ(summary.sequences, 415u);
  EXPECT_EQ(summary.frames, s.frames);
  EXPECT_TRUE(summary.depthOnly);
  EXPECT_EQ(summary.instances.size(), 13u);
  EXPECT_EQ(summary.instances.at("draw_x").at("train"), 15u);
  EXPECT_EQ(summary.instances.at("wave").at("test"), 16u);
  const auto index = armi::readIndex(tmp.path / "utd");
  for (const auto& e : index.sequences) {
    const auto f = utd::parseFileName(e.id + "_depth.mat");
    ASSERT_TRUE(f.has_value()) << e.id;
    EXPECT_EQ(e.split, f->subject % 2 ? armi::Split::Train : armi::Split::Test) << e.id;
    EXPECT_EQ(e.subject, "s" + std::to_string(f->subject)) << e.id;  // cross-validation's groups
  }
}

// A validation split of training subjects only: the chosen subjects go where
// they are told, the others are left out, and contradictory lists are refused.
TEST(UtdMhad, SubjectListsMakeAValidationSplit) {
  ADHUC_REQUIRE_SHARED_DATA(kDepth);
  TempDir tmp;
  const fs::path folder = tmp.path / "Depth";
  fs::create_directories(folder);
  for (const char* f : {"a1_s1_t1_depth.mat", "a1_s2_t1_depth.mat", "a1_s5_t1_depth.mat"})
    fs::create_symlink(sharedData(kDepth) / f, folder / f);
  const auto s = utd::importDataset(folder, tmp.path / "val", {}, {{1}, {5}});
  EXPECT_EQ(s.sequences, 2u);
  EXPECT_EQ(s.train, 1u);
  EXPECT_EQ(s.test, 1u);
  const auto index = armi::readIndex(tmp.path / "val");
  ASSERT_EQ(index.sequences.size(), 2u);
  EXPECT_EQ(index.sequences[0].id, "a01_s1_t1");
  EXPECT_EQ(index.sequences[0].split, armi::Split::Train);
  EXPECT_EQ(index.sequences[1].id, "a01_s5_t1");
  EXPECT_EQ(index.sequences[1].split, armi::Split::Test);
  for (const utd::SubjectSplit& bad :
       {utd::SubjectSplit{{1, 3}, {3}}, utd::SubjectSplit{{9}, {2}}, utd::SubjectSplit{{}, {2}}}) {
    EXPECT_THROW(utd::importDataset(folder, tmp.path / "bad", {}, bad), InvalidArgument);
    EXPECT_FALSE(fs::exists(tmp.path / "bad"));
  }
  // Only subjects that are not in the folder: named as such.
  try {
    utd::importDataset(folder, tmp.path / "none", {}, {{3}, {7}});
    ADD_FAILURE() << "accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("chosen subjects"), std::string::npos) << e.what();
  }
}
