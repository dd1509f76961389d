#pragma once
// Detection and tracking scores against ground truth: precision, recall,
// CLEAR MOT's MOTA and identity switches (Bernardin and Stiefelhagen 2008)
// and IDF1 (Ristani et al. 2016). A reported person matches a true one when
// their 3D centres are within 0.5 m or their boxes overlap with IoU >= 0.5
// (../shared/formats/armi-dataset.md). True persons less than half visible
// are "don't care": finding them is not required, and a report matched to
// one is neither right nor wrong (docs/localization.md).
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "adhuc/frame.hpp"
#include "adhuc/tracking/tracker.hpp"

namespace adhuc::evaluation {

// Intersection over union of two pixel boxes (0 when either is empty).
double iou(const Rect& a, const Rect& b) noexcept;

// The ARMI matching rule for one frame: centres (the true centre, the
// report's point centroid) within `maxDistanceM`, or IoU >= `minIoU`. The
// distance and the IoU come back through the pointers when given.
bool armiMatch(const PersonTruth& truth, const tracking::AffiliationRegion& report,
               double maxDistanceM = 0.5, double minIoU = 0.5, double* distanceM = nullptr,
               double* overlap = nullptr);

struct TrackingMetrics {
  std::int64_t frames = 0;
  std::int64_t truths = 0;   // evaluated true persons over all frames
  std::int64_t reports = 0;  // reported persons, less those matched to don't-care ones
  std::int64_t tp = 0, fp = 0, fn = 0, idSwitches = 0;
  std::int64_t idtp = 0;  // frames where the identity-level matching agrees
  double precision = 0, recall = 0, mota = 0, idf1 = 0;
};

class TrackingEvaluator {
 public:
  struct Parameters {
    double maxDistanceM = 0.5;
    double minIoU = 0.5;
    double minVisible = 0.5;  // below: don't care
  };
  TrackingEvaluator();
  explicit TrackingEvaluator(Parameters p);
  // Identities restart with each sequence.
  void beginSequence();
  // Returns, per report, whether it was a false positive.
  std::vector<bool> addFrame(const std::vector<PersonTruth>& truth,
                             const std::vector<tracking::AffiliationRegion>& reported);
  TrackingMetrics result() const;  // over every sequence so far

 private:
  bool matches(const PersonTruth& t, const tracking::AffiliationRegion& r, double* cost) const;
  void closeSequence();
  Parameters p_;
  TrackingMetrics m_;
  // Per sequence: last matched report id per true id (MOT), and frames in
  // which each (true id, report id) pair is within the threshold (IDF1).
  std::map<int, int> lastMatch_;
  std::map<int, int> current_;
  std::map<std::pair<int, int>, std::int64_t> together_;
  bool open_ = false;
};

}  // namespace adhuc::evaluation
