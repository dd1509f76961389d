#pragma once
// The UTD-MHAD depth data set (Chen, Jafari, Kehtarnavaz, ICIP 2015) turned
// into a depth-only ARMI dataset: one sequence per aA_sS_tT_depth.mat file,
// labels from the file name, the standard split (subjects 1, 3, 5, 7 train;
// 2, 4, 6, 8 test), one person per sequence whose box and centre come from
// the non-zero pixels (the data set's background is already zeroed).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/sources/armi_dataset.hpp"

namespace adhuc::utd {

struct FileName {
  int action = 0;   // 1-27
  int subject = 0;  // 1-8
  int trial = 0;    // 1-4
};
// "a3_s7_t2_depth.mat" -> {3, 7, 2}; nullopt for any other name.
std::optional<FileName> parseFileName(const std::string& name);

// Activity name of UTD-MHAD action 1-27 ("swipe_left", ..., "squat").
const std::string& actionName(int action);

// Kinect v1 depth intrinsics at UTD-MHAD's 320x240 (docs/formats.md):
// OpenNI's default depth focal length 575.8 px at 640x480, halved.
CameraIntrinsics camera();

// The `d_depth` variable: uint16 depth in mm, 240 x 320 x N (MATLAB column-
// major). Throws DataError naming the file (missing, truncated, wrong type).
std::vector<Image<std::uint16_t>> readDepthMat(const std::filesystem::path& matFile);

// Ground truth of one frame: the bounding box of the non-zero pixels and the
// mean of their back-projected 3D points; nothing if the frame is empty.
std::optional<PersonTruth> personFromNonZero(const Image<std::uint16_t>& depthMm,
                                             const CameraIntrinsics& cam);

struct ImportSummary {
  std::size_t sequences = 0;
  std::vector<std::string> activities;
  std::size_t train = 0, test = 0;
  std::int64_t frames = 0;
};

// Which subjects' sequences go to which split. The default is the data
// set's standard cross-subject protocol; another choice (e.g. train 1, 3 and
// test 5, 7) is a validation split made of training subjects only, for
// choosing a parameter without looking at the test subjects. Subjects in
// neither list are left out.
struct SubjectSplit {
  std::vector<int> train{1, 3, 5, 7};
  std::vector<int> test{2, 4, 6, 8};
};

// Imports every *_depth.mat in `depthFolder` of a subject in `split` into a
// new ARMI dataset at `out` (written atomically). onFile(done, total)
// reports progress. Throws InvalidArgument if a subject is outside 1-8 or in
// both lists, or a list is empty.
ImportSummary importDataset(const std::filesystem::path& depthFolder,
                            const std::filesystem::path& out,
                            const std::function<void(std::size_t, std::size_t)>& onFile = {},
                            const SubjectSplit& split = {});

}  // namespace adhuc::utd
