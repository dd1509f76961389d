#pragma once
// The last rejector of the cascade (METHOD.md sec. 2, rejector 4): the
// candidate projected to a small color image with its background masked out,
// placed by its real size, described by Dalal-Triggs HOG and scored by a
// linear SVM. Models: the engine's own (trained on simulated scenes, shipped
// in models/), PCL's and OpenCV's real-image person models, or one trained
// by `adhuc train-rejector`. Decisions: docs/localization.md.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/image.hpp"
#include "adhuc/localization/localizer.hpp"

namespace adhuc::localization {

// Where a metric window (metresTall > 0) is anchored.
enum class WindowAnchor {
  // Its bottom row on the ground below the candidate's centroid: needs a
  // ground plane (the color rejector's window).
  Ground,
  // Its top row a tenth of metresTall above the candidate's highest point,
  // "up" being the ground's normal or, with no ground in view, the camera's
  // -y (the camera held upright): head and shoulders at the same rows
  // whatever the body's height, legs hidden or no floor in view (the depth
  // rejector's window).
  Top,
};

// What the window image shows.
enum class WindowInput {
  Color,  // the candidate's color pixels
  // Its depth as grey: 160 at the centroid's depth, 190 levels per metre
  // nearer (brighter) or farther, clamped to 64-255; black where there is
  // no reading or (masked) outside the blob, so the silhouette is always
  // an edge of at least 64 levels.
  Depth,
};

// How a candidate becomes the classifier's input image.
struct PersonWindow {
  int width = 64, height = 96;  // the paper's 96x64, read as 96 rows by 64 columns
  // > 0: the window spans this many metres up from the ground (its bottom
  // row), whatever the candidate: a 0.6 m robot stays small in it and an
  // occluded person keeps their place ("placed by its real size").
  float metresTall = 2.4f;
  // metresTall == 0: the window is scaled so that the candidate's actual
  // height fills this fraction of it, centred (the convention of models
  // trained on person crops: PCL's and INRIA's 0.75).
  float personFraction = 0.75f;
  bool maskBackground = true;  // pixels not in the candidate's blob are black
  WindowAnchor anchor = WindowAnchor::Ground;
  WindowInput input = WindowInput::Color;
};

// The depth rejector's window (HogModel::simDepthDefault): 64x96 pixels over
// 1.2 m from just above the candidate's top (1.25 cm a pixel), its depth
// shown, background masked: head, shoulders and torso at fixed rows.
PersonWindow depthWindow();

enum class HogDescriptor {
  DalalTriggs,  // cv::HOGDescriptor: 8x8 cells, 16x16 blocks, stride 8, 9 bins, L2-Hys
  Pcl,          // pcl::people::HOG (Dollar's toolbox variant, 64x128 only)
};

struct HogModel {
  std::string name;
  HogDescriptor descriptor = HogDescriptor::DalalTriggs;
  PersonWindow window;
  std::vector<float> weights;
  float bias = 0;       // score = weights . hog + bias
  float threshold = 0;  // a candidate is a person when score >= threshold
  // cv::HOGDescriptor's square-root gamma before the gradients: OpenCV's
  // own pedestrian model was trained with it (its default constructor's
  // setting). Off for the engine's models, trained without it. In files:
  // "gamma_correction", written only when on.
  bool gammaCorrection = false;

  // The engine's default: trained on simulated scenes (models/README.md says how).
  static std::shared_ptr<const HogModel> simDefault();
  // The engine's default for depth-only frames: HOG of the depth window
  // (WindowInput::Depth, WindowAnchor::Top), trained on simulated scenes
  // and real recordings of rooms without people (models/README.md).
  static std::shared_ptr<const HogModel> simDepthDefault();
  // PCL's trained linear SVM (people/data/trainedLinearSVMForPeopleDetectionWithHOG.yaml).
  static HogModel pcl(const std::filesystem::path& yaml);
  // OpenCV's Dalal-Triggs pedestrian detector (cv::HOGDescriptor::getDefaultPeopleDetector).
  static HogModel openCvPedestrian();
  // A model written by save(); DataError naming the file and field on a defect.
  static HogModel load(const std::filesystem::path& json);
  // The same from a model's text; `where` names it in errors.
  static HogModel fromJsonText(const std::string& text, const std::string& where);
  // "sim", "sim-depth", "opencv", "pcl:YAML" or a model file's path.
  static HogModel fromSpec(const std::string& spec);
  void save(const std::filesystem::path& json) const;  // atomically
  std::string toJson() const;
  std::size_t featureCount() const;  // what `weights` must hold for this descriptor and window
  // weights . features + bias, for features of featureCount() values.
  double score(const std::vector<float>& features) const;
  // 16 hex digits identifying what the model computes (descriptor, window,
  // gamma, weights, bias, threshold; not its name): two files with the same
  // name but other weights differ here. Recognition models record it.
  std::string fingerprint() const;
};

// The candidate in the model's window: its color pixels, or its depth as
// grey (window.input), black outside the frame and, if masked, outside the
// blob. Empty if the window needs color the frame lacks, or a ground for a
// ground-anchored metric window and none is known.
Image<Rgb8> projectCandidate(const RgbdFrame& frame, const OrganizedCloud& cloud,
                             const Candidate& candidate, const std::optional<Plane>& ground,
                             const PersonWindow& window);

// HOG of a window image of the model's size (`gamma`: Dalal-Triggs only).
std::vector<float> hogFeatures(const Image<Rgb8>& window, HogDescriptor descriptor,
                               bool gamma = false);
float hogScore(const HogModel& model, const Image<Rgb8>& window);

// L2-regularized hinge-loss linear SVM by dual coordinate descent (Hsieh et
// al., ICML 2008; liblinear's solver 3), the bias learned as a constant
// feature of value 1. Classes weighted by their counts. Deterministic.
struct LinearSvmTraining {
  double c = 0.01;  // Dalal and Triggs' C for HOG
  int maxEpochs = 500;
  double tolerance = 0.01;  // projected-gradient gap that stops it
  std::uint64_t seed = 1;   // order of the coordinate sweeps
};
struct LinearSvm {
  std::vector<float> weights;
  float bias = 0;
  int epochs = 0;
};
LinearSvm trainLinearSvm(const std::vector<std::vector<float>>& x, const std::vector<int>& y,
                         const LinearSvmTraining& options = {});

}  // namespace adhuc::localization
