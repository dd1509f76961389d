// CLEAR MOT and IDF1 (docs/localization.md, "Evaluation").
#include "adhuc/evaluation/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace adhuc::evaluation {

using tracking::AffiliationRegion;
using tracking::assignMinCost;

namespace {

constexpr double kForbidden = 1e6;

// Identity-level true positives: the assignment of true ids to report ids
// that maximizes the frames they spend matched.
std::int64_t identityTruePositives(const std::map<std::pair<int, int>, std::int64_t>& together) {
  std::vector<int> truths, reports;
  for (const auto& [k, n] : together) truths.push_back(k.first), reports.push_back(k.second);
  std::sort(truths.begin(), truths.end());
  truths.erase(std::unique(truths.begin(), truths.end()), truths.end());
  std::sort(reports.begin(), reports.end());
  reports.erase(std::unique(reports.begin(), reports.end()), reports.end());
  if (truths.empty()) return 0;
  std::vector<std::vector<double>> cost(truths.size(), std::vector<double>(reports.size(), 0.0));
  for (const auto& [k, n] : together) {
    const auto t = std::lower_bound(truths.begin(), truths.end(), k.first) - truths.begin();
    const auto r = std::lower_bound(reports.begin(), reports.end(), k.second) - reports.begin();
    cost[std::size_t(t)][std::size_t(r)] = -double(n);
  }
  const std::vector<int> a = assignMinCost(cost, kForbidden);
  std::int64_t sum = 0;
  for (std::size_t t = 0; t < a.size(); ++t)
    if (a[t] >= 0) sum += std::int64_t(-cost[t][std::size_t(a[t])]);
  return sum;
}

}  // namespace

double iou(const Rect& a, const Rect& b) noexcept {
  if (a.empty() || b.empty()) return 0.0;
  const std::int64_t x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const std::int64_t x1 = std::min(std::int64_t(a.x) + a.width, std::int64_t(b.x) + b.width),
                     y1 = std::min(std::int64_t(a.y) + a.height, std::int64_t(b.y) + b.height);
  if (x1 <= x0 || y1 <= y0) return 0.0;
  const double inter = double(x1 - x0) * double(y1 - y0);
  return inter / (double(a.area()) + double(b.area()) - inter);
}

bool armiMatch(const PersonTruth& t, const AffiliationRegion& r, double maxDistanceM, double minIoU,
               double* distanceM, double* overlap) {
  const double dx = t.center[0] - r.centroid[0], dy = t.center[1] - r.centroid[1],
               dz = t.center[2] - r.centroid[2];
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double o = iou(t.box, r.box);
  if (distanceM) *distanceM = d;
  if (overlap) *overlap = o;
  return d <= maxDistanceM || o >= minIoU;
}

TrackingEvaluator::TrackingEvaluator() : TrackingEvaluator(Parameters{}) {}
TrackingEvaluator::TrackingEvaluator(Parameters p) : p_(p) {}

bool TrackingEvaluator::matches(const PersonTruth& t, const AffiliationRegion& r,
                                double* cost) const {
  double d = 0, o = 0;
  if (!armiMatch(t, r, p_.maxDistanceM, p_.minIoU, &d, &o)) return false;
  if (cost) *cost = std::min(d / p_.maxDistanceM, 1.0 - o);
  return true;
}

void TrackingEvaluator::closeSequence() {
  if (!open_) return;
  m_.idtp += identityTruePositives(together_);
  together_.clear();
  lastMatch_.clear();
  current_.clear();
  open_ = false;
}

void TrackingEvaluator::beginSequence() {
  closeSequence();
  open_ = true;
}

std::vector<bool> TrackingEvaluator::addFrame(const std::vector<PersonTruth>& truth,
                                              const std::vector<AffiliationRegion>& reported) {
  if (!open_) beginSequence();
  ++m_.frames;
  auto evaluated = [&](const PersonTruth& t) { return t.visible.value_or(1.0) >= p_.minVisible; };
  // Reports matched to a don't-care person are set aside first.
  std::vector<AffiliationRegion> reps;
  std::vector<std::size_t> repOf;  // index in `reported`
  {
    std::vector<std::vector<double>> cost(reported.size(),
                                          std::vector<double>(truth.size(), kForbidden));
    for (std::size_t r = 0; r < reported.size(); ++r)
      for (std::size_t t = 0; t < truth.size(); ++t) {
        double c = 0;
        if (matches(truth[t], reported[r], &c)) cost[r][t] = c;
      }
    const std::vector<int> a = assignMinCost(cost, kForbidden);
    for (std::size_t r = 0; r < reported.size(); ++r)
      if (a[r] < 0 || evaluated(truth[std::size_t(a[r])]))
        reps.push_back(reported[r]), repOf.push_back(r);
  }
  std::vector<PersonTruth> gts;
  for (const auto& t : truth)
    if (evaluated(t)) gts.push_back(t);
  m_.truths += std::int64_t(gts.size());
  m_.reports += std::int64_t(reps.size());
  // IDF1: every pair within the threshold counts.
  for (const auto& t : gts)
    for (const auto& r : reps)
      if (matches(t, r, nullptr)) ++together_[{t.id, r.id}];
  // CLEAR MOT: last frame's correspondences are kept while still valid,
  // the rest assigned at least cost.
  std::vector<int> gtMatch(gts.size(), -1);
  std::vector<char> repUsed(reps.size(), 0);
  for (std::size_t t = 0; t < gts.size(); ++t) {
    auto it = current_.find(gts[t].id);
    if (it == current_.end()) continue;
    for (std::size_t r = 0; r < reps.size(); ++r)
      if (!repUsed[r] && reps[r].id == it->second && matches(gts[t], reps[r], nullptr)) {
        gtMatch[t] = int(r), repUsed[r] = 1;
        break;
      }
  }
  std::vector<std::size_t> ts, rs;
  for (std::size_t t = 0; t < gts.size(); ++t)
    if (gtMatch[t] < 0) ts.push_back(t);
  for (std::size_t r = 0; r < reps.size(); ++r)
    if (!repUsed[r]) rs.push_back(r);
  std::vector<std::vector<double>> cost(ts.size(), std::vector<double>(rs.size(), kForbidden));
  for (std::size_t a = 0; a < ts.size(); ++a)
    for (std::size_t b = 0; b < rs.size(); ++b) {
      double c = 0;
      if (matches(gts[ts[a]], reps[rs[b]], &c)) cost[a][b] = c;
    }
  const std::vector<int> a = assignMinCost(cost, kForbidden);
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (a[i] >= 0) gtMatch[ts[i]] = int(rs[std::size_t(a[i])]), repUsed[rs[std::size_t(a[i])]] = 1;
  current_.clear();
  for (std::size_t t = 0; t < gts.size(); ++t) {
    if (gtMatch[t] < 0) {
      ++m_.fn;
      continue;
    }
    ++m_.tp;
    const int rid = reps[std::size_t(gtMatch[t])].id;
    auto last = lastMatch_.find(gts[t].id);
    if (last != lastMatch_.end() && last->second != rid) ++m_.idSwitches;
    lastMatch_[gts[t].id] = rid;
    current_[gts[t].id] = rid;
  }
  std::vector<bool> falsePositive(reported.size(), false);
  for (std::size_t r = 0; r < reps.size(); ++r) {
    m_.fp += !repUsed[r];
    falsePositive[repOf[r]] = !repUsed[r];
  }
  return falsePositive;
}

TrackingMetrics TrackingEvaluator::result() const {
  TrackingMetrics m = m_;
  m.idtp += identityTruePositives(together_);
  // Nothing reported: nothing wrong was; nobody to find: nobody was missed.
  m.precision = m.tp + m.fp ? double(m.tp) / double(m.tp + m.fp) : 1.0;
  m.recall = m.truths ? double(m.tp) / double(m.truths) : 1.0;
  m.mota = m.truths ? 1.0 - double(m.fn + m.fp + m.idSwitches) / double(m.truths) : 0.0;
  m.idf1 = m.truths + m.reports ? 2.0 * double(m.idtp) / double(m.truths + m.reports) : 0.0;
  return m;
}

}  // namespace adhuc::evaluation
