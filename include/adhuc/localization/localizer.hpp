#pragma once
// Human localization, METHOD.md section 1 and the geometric half of the
// rejector cascade (section 2): ground and ceiling planes removed by RANSAC,
// depths of interest from a Parzen-window density of the remaining depths,
// connected blobs inside each depth of interest as candidates, then the
// height, size and surface-normal rejectors. Each stage is its own class with
// the paper's parameters as defaults (docs/localization.md).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "adhuc/frame.hpp"

namespace adhuc::localization {

struct HogModel;  // hog_rejector.hpp

using Vec3 = std::array<float, 3>;

// The frame's valid depth pixels as 3D points (camera frame), on a grid of
// every `step`-th pixel: point (u, v) of the grid is pixel (u step, v step).
struct OrganizedCloud {
  int width = 0, height = 0, step = 1;
  std::vector<Vec3> points;  // width x height; z = 0 where there is no reading
  const Vec3& at(int u, int v) const {
    return points[std::size_t(v) * std::size_t(width) + std::size_t(u)];
  }
  static OrganizedCloud fromFrame(const RgbdFrame& frame, int step);
};

// n . p + d = 0, unit n pointing up (away from the floor, toward the room).
struct Plane {
  Vec3 normal{0, -1, 0};
  float d = 0;
  float distance(const Vec3& p) const {
    return normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] + d;
  }
};

// Ground and ceiling by RANSAC (PCL's sample consensus, a plane within
// maxTiltDeg of the camera's vertical), each searched first near last
// frame's plane so that it follows a moving camera.
class PlaneRemoval {
 public:
  struct Parameters {
    float inlierDistanceM = 0.05f;  // a point this close to a plane belongs to it
    float maxTiltDeg = 60.0f;       // camera roll/pitch the planes may have
    float trackDistanceM = 0.25f;   // last frame's plane is searched within this
    int iterations = 150;
    int minInliers = 200;  // of the RANSAC sample (every 4th grid point); fewer: no such plane
    // A plane missing last frame is searched for from scratch only every
    // this many frames (1: every frame). A ceiling or floor coming into view
    // is found within a third of a second at 30 Hz.
    int rescanFrames = 10;
  };
  struct Result {
    std::optional<Plane> ground, ceiling;
    std::vector<std::uint8_t> removed;  // per cloud point: on the ground or ceiling
  };
  PlaneRemoval();
  explicit PlaneRemoval(Parameters p);
  Result apply(const OrganizedCloud& cloud);
  void reset() { lastGround_.reset(), lastCeiling_.reset(), calls_ = 0; }

 private:
  Parameters p_;
  std::optional<Plane> lastGround_, lastCeiling_;
  std::int64_t calls_ = 0;
};

struct DepthInterval {
  float centreM = 0, nearM = 0, farM = 0;
  float mass = 0;  // points near the maximum
};

// METHOD.md sec. 1: a Parzen-window (Gaussian kernel) density of the
// remaining depths; each local maximum is a depth of interest, the interval
// of width 1.0 m centred on it.
class DepthOfInterest {
 public:
  struct Parameters {
    float widthM = 1.0f;                       // paper sec. IV
    float bandwidthM = 0.15f;                  // kernel sigma (docs/localization.md)
    float binM = 0.02f;                        // density sampled every 2 cm
    float minDepthM = 0.5f, maxDepthM = 8.0f;  // Kinect range
    int minPoints = 60;  // a maximum needs this many points within +-bandwidth
  };
  DepthOfInterest();
  explicit DepthOfInterest(Parameters p);
  std::vector<DepthInterval> find(const std::vector<float>& depthsM) const;
  const Parameters& parameters() const { return p_; }

 private:
  Parameters p_;
};

struct Candidate {
  std::vector<int> points;  // indices into the cloud
  Vec3 centroid{}, min{}, max{};
  float topHeightM = 0;  // highest point above the ground (actual height)
  float widthM = 0;      // extent across the view
  float planarity = 0;   // smallest over largest variance of its points: near 0 for a plane
  Rect box;              // in full-resolution pixels
  int interval = -1;     // which depth of interest
  float hogScore = 0;    // the HOG rejector's score, if it ran (LocalizationResult::hogSkipped)
  // hogScore less the model's threshold, when the HOG rejector judged this
  // candidate (not when it was skipped or the window could not be formed).
  std::optional<float> hogMargin;
};

enum class Rejector { TooFewPoints, Height, Size, SurfaceNormal, Hog };
inline constexpr std::size_t kRejectorCount = 5;
const char* rejectorName(Rejector r);

struct LocalizationResult {
  std::optional<Plane> ground, ceiling;
  std::vector<DepthInterval> intervals;
  std::vector<Candidate> people;                 // accepted
  std::vector<Candidate> rejected;               // for training negatives and pictures
  std::vector<Rejector> rejectedBy;              // parallel to `rejected`
  std::array<int, kRejectorCount> rejections{};  // per Rejector
  // No ground plane: the height rejector judged only the blob's own vertical
  // extent against minHeightM.
  bool heightSkipped = false;
  // The HOG rejector did not run: "depth only" (no color), "no ground" (a
  // metric window needs it) or "disabled"; empty when it ran.
  std::string hogSkipped;
  OrganizedCloud cloud;  // the points the candidates index
  // Wall time of each stage, milliseconds (names: kStageNames).
  std::array<double, 5> stageMs{};
};
inline constexpr std::array<const char*, 5> kStageNames{"planes", "depth_of_interest", "candidates",
                                                        "geometric_rejectors", "hog"};

// The whole geometric localizer for one frame.
class Localizer {
 public:
  struct Parameters {
    int gridStep = 2;  // work on every 2nd pixel (320x240 points)
    float neighbourJumpM =
        0.08f;            // grid neighbours join a blob if their depths differ less (+2% of z)
    int minPoints = 120;  // smaller blobs are noise
    float minHeightM = 0.4f, maxHeightM = 2.3f;  // paper sec. IV
    float maxSizeM2 = 4.0f;                      // paper sec. IV
    float planarityRatio = 0.002f;  // smallest/largest variance below this: a plane (wall, desk)
    float maxPersonWidthM = 0.7f;   // wider blobs are split at heads (touching people)
    float headProminenceM = 0.15f;  // a head rises this far above the shoulders beside it
    // Blobs whose centroids are closer than this on the ground are parts of
    // one body (an arm or a leg cut off by a depth jump or an interval edge).
    float mergeDistanceM = 0.3f;
    // Person-aware segmentation (not in the paper; docs/localization.md
    // "Occluders a person touches"): a candidate that holds the centroid of
    // a person found in the last frame keeps only its points within this
    // depth of that person; the rest (a box's front, which a person's hands
    // on its top join to the body) is judged on its own. 0: off.
    float bodyDepthM = 0.5f;
    // How far a person's centroid may move between frames and still own the
    // candidate that holds it (4.5 m/s at 30 Hz).
    float bodyMotionM = 0.15f;
    // Person-aware segmentation, second rule (not in the paper;
    // docs/localization.md "A sudden join"): a candidate that holds the
    // centroid of one person of the last frame and has more than this many
    // times that person's points keeps only its points within the person's
    // last extent (grown by bodyMotionM); the rest (an occluder joined in one
    // frame) is judged on its own. A body seen whole again after a part was
    // hidden grows at the speed of the motion, not by this factor in a frame.
    // 0: off.
    float suddenGrowthFactor = 3.0f;
    // Person-aware merge (not in the paper; docs/localization.md "Parts of a
    // body the last frame saw whole"): pieces whose centroids lie within this
    // distance on the ground of one person found in the last frame are that
    // person's body, split by a new depth jump (a bending torso comes
    // forward of the legs), and join, even where their centroids are farther
    // apart than mergeDistanceM. 0: off.
    float lastPersonMergeM = 0.3f;
    // Person-wide slices (not in the paper; docs/localization.md "Contact
    // cases"): a candidate wider than maxPersonWidthM that the size or the
    // appearance rejector refuses is tried again as slices of one person's
    // width around its highest points (at most this many; 0: off), and the
    // first slice the cascade accepts is a person: someone touching a desk
    // or a screen joins it in one blob, whose window is no person's.
    int contactSlices = 3;
    // ... only nearer than this: farther, the sensor's depth steps (10 cm at
    // 6 m for a Kinect v1) leave a wall piece under a screen as rough as a
    // body, and its slices pass for people.
    float contactSliceMaxDepthM = 5.0f;
    // Fragments (not in the paper; docs/localization.md "Fragments of a
    // person"): an accepted candidate with fewer than fragmentShare of the
    // points of a larger one, its centroid inside the larger's extent grown
    // by fragmentMarginM and its top no higher, is part of that body (an arm
    // cut off by a depth jump, whose metric window shows the body beside it)
    // and joins it. 0: off.
    float fragmentShare = 0.15f;
    float fragmentMarginM = 0.3f;
    // The HOG rejector: on by default with `hog` (null: the shipped model,
    // HogModel::simDefault()); useHog = false stops the cascade before it.
    bool useHog = true;
    std::shared_ptr<const HogModel> hog;
    // The same stage on frames without color (not in the paper;
    // docs/localization.md "Depth-only frames"): a model whose window shows
    // depth (WindowInput::Depth), `depthHog` (null: the shipped one,
    // HogModel::simDepthDefault()); useDepthHog = false: depth-only frames
    // stop the cascade before it.
    bool useDepthHog = true;
    std::shared_ptr<const HogModel> depthHog;
    PlaneRemoval::Parameters planes;
    DepthOfInterest::Parameters depthOfInterest;
  };
  Localizer();
  explicit Localizer(Parameters p);
  LocalizationResult localize(const RgbdFrame& frame);
  const Parameters& parameters() const { return p_; }
  const HogModel* hogModel() const { return hog_.get(); }            // null: no HOG stage
  const HogModel* depthHogModel() const { return depthHog_.get(); }  // null: none on depth only
  // Forgets the planes and the people followed from earlier frames (a new
  // sequence).
  void reset() { planes_.reset(), lastPeople_.clear(), lastBodies_.clear(); }

 private:
  Parameters p_;
  PlaneRemoval planes_;
  DepthOfInterest doi_;
  std::shared_ptr<const HogModel> hog_, depthHog_;
  std::vector<Vec3> lastPeople_;  // centroids of the last frame's people
  struct LastBody {
    Vec3 min{}, max{};
    std::size_t points = 0;
  };
  std::vector<LastBody> lastBodies_;  // and their extents, in the same order
};

}  // namespace adhuc::localization
