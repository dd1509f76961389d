#pragma once
// Following people over time (METHOD.md sec. 2): loose association (a
// candidate within 0.5 m of a person's predicted position), then tight
// association by each person's color appearance model, learned and updated
// online with online AdaBoost; track birth, death and re-identification
// after short occlusions. The output per person per frame is the
// affiliation region A_h that the feature stages work inside.
// Decisions: docs/localization.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/localization/localizer.hpp"
#include "adhuc/tracking/online_boosting.hpp"

namespace adhuc::tracking {

using localization::Vec3;

// A_h = {x, y, z, t, s_x, s_y, s_z}: the cube holding person h in frame t.
struct AffiliationRegion {
  int id = 0;              // the person's identity, stable over time
  std::int64_t frame = 0;  // t
  Vec3 center{};           // cube centre (x, y, z), metres, camera frame
  Vec3 size{};             // s_x, s_y, s_z, metres
  Vec3 centroid{};         // mean of the person's points (what ground truth centres are)
  Rect box;                // the person's pixels in the image
  float heightM = 0;       // actual height above the ground (0 when no ground is seen)
  int candidate = -1;      // index into LocalizationResult::people of this frame
};

// The appearance a person's model learns from: color in three horizontal
// bands of the body (head and shoulders, torso, legs), background masked;
// for depth-only frames, the body's shape only. Same length either way.
std::vector<float> appearanceFeatures(const RgbdFrame& frame,
                                      const localization::OrganizedCloud& cloud,
                                      const localization::Candidate& c);
inline constexpr int kAppearanceFeatures = 3 * 12 + 5;

class Tracker {
 public:
  struct Parameters {
    float looseDistanceM = 0.5f;  // paper: loose match within 0.5 m
    // Tight association: cost = distance / looseDistance - appearanceWeight
    // x confidence, so a strong appearance match beats a slightly nearer one.
    float appearanceWeight = 0.5f;
    // A new track is reported after this many hits in a row (measured: 3, 5
    // and 8 on the benchmark, docs/localization.md; 5 is the best IDF1).
    int confirmFrames = 5;
    // No track is born from a candidate whose box lies inside the box of a
    // confirmed person of this frame at least this much nearer the camera
    // (metres of depth; 0 turns it off): what shows of a thing behind a
    // person, inside the person's outline, is seen through the gaps of a
    // body (not in the paper; docs/localization.md).
    float hiddenBirthDepthM = 0.5f;
    // A new track is confirmed only when the mean HOG margin (score less
    // the rejector's threshold, Candidate::hogMargin) of its last
    // confirmFrames candidates is at least this: the rejector judges one
    // frame at the threshold that keeps 99% of its training positives; a
    // birth asks its frames together for more. In the score units of the
    // rejector's model: the default was measured with the shipped model
    // (HogModel::simDefault); for another model set it (the command line
    // turns it off for OpenCV's and PCL's). Candidates HOG did not judge
    // (depth only, no window) count as meeting it; with confirmFrames 1 it
    // does not apply; 0 turns it off. Not in the paper; docs/localization.md.
    float birthHogMargin = 0.3f;
    int maxLostFrames = 45;     // a missed track may be re-identified for 1.5 s
    float reidSpeedMps = 1.5f;  // how far a hidden person may have walked, per second
    float reidMaxDistanceM = 2.0f;
    float reidMinConfidence = 0.0f;  // appearance needed to re-identify
    float velocityDamping = 0.7f;    // of the constant-velocity prediction
    OnlineBoostedClassifier::Parameters appearance;
  };
  struct Track {
    int id = 0;
    Vec3 position{}, velocity{};  // centroid, metres and metres per frame
    int hits = 0, misses = 0;     // consecutive
    bool confirmed = false;
    std::int64_t lastFrame = 0;
    // While tentative, the HOG margins of its last confirmFrames candidates;
    // once confirmed, those it was confirmed on.
    std::vector<float> birthMargins;
    double meanBirthMargin() const;  // 0 when it holds none

    OnlineBoostedClassifier model{kAppearanceFeatures};
  };
  struct Counts {
    std::int64_t births = 0, deaths = 0, reidentified = 0;
  };

  Tracker();
  explicit Tracker(Parameters p);
  // The affiliation regions of this frame's confirmed people.
  std::vector<AffiliationRegion> update(const RgbdFrame& frame,
                                        const localization::LocalizationResult& people);
  void reset();
  const std::vector<Track>& tracks() const { return tracks_; }
  const Counts& counts() const { return counts_; }
  const Parameters& parameters() const { return p_; }

 private:
  Parameters p_;
  std::vector<Track> tracks_;
  int nextId_ = 1;
  Counts counts_;
  std::optional<localization::Plane> ground_;
  float groundDistance(const Vec3& a, const Vec3& b) const;
  void noteBirthMargin(Track& t, const localization::Candidate& c) const;
  bool birthEvidenceHolds(const Track& t) const;
  void confirm(Track& t);
};

// Minimum-cost assignment of rows to columns (Hungarian method, O(n^3)) over
// a rows x cols cost matrix; entries >= `forbidden` are never assigned.
// Returns, per row, its column or -1.
std::vector<int> assignMinCost(const std::vector<std::vector<double>>& cost, double forbidden);

}  // namespace adhuc::tracking
