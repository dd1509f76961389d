// Loose and tight association, track life and affiliation regions
// (METHOD.md sec. 2); decisions in docs/localization.md.
#include "adhuc/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace adhuc::tracking {

using localization::Candidate;
using localization::LocalizationResult;
using localization::OrganizedCloud;

std::vector<int> assignMinCost(const std::vector<std::vector<double>>& cost, double forbidden) {
  const std::size_t rows = cost.size(), cols = rows ? cost[0].size() : 0;
  std::vector<int> out(rows, -1);
  if (!rows || !cols) return out;
  // The Hungarian method with potentials (Kuhn-Munkres, Jonker-Volgenant's
  // shortest augmenting paths) needs rows <= columns: transpose otherwise.
  const bool t = rows > cols;
  const std::size_t n = t ? cols : rows, m = t ? rows : cols;
  auto a = [&](std::size_t i, std::size_t j) {
    const double c = t ? cost[j][i] : cost[i][j];
    return std::min(c, forbidden);
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(m + 1, 0);
  std::vector<std::size_t> p(m + 1, 0), way(m + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (std::size_t j = 0; j <= m; ++j) {
        if (used[j])
          u[p[j]] += delta, v[j] -= delta;
        else
          minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  for (std::size_t j = 1; j <= m; ++j) {
    if (!p[j]) continue;
    const std::size_t r = t ? j - 1 : p[j] - 1, c = t ? p[j] - 1 : j - 1;
    if (cost[r][c] < forbidden) out[r] = int(c);
  }
  return out;
}

std::vector<float> appearanceFeatures(const RgbdFrame& frame, const OrganizedCloud& cloud,
                                      const Candidate& c) {
  std::vector<float> f(std::size_t(kAppearanceFeatures), 0.0f);
  if (c.points.empty()) return f;
  // Bands by height within the body (Drillis-Contini: the crotch at 0.47 of
  // the height, the shoulders at 0.82), measured from the blob's lowest
  // point when the legs are hidden.
  float lo = 1e9f, hi = -1e9f;
  for (int i : c.points) {
    const float y = -cloud.points[std::size_t(i)][1];
    lo = std::min(lo, y), hi = std::max(hi, y);
  }
  const float span = std::max(hi - lo, 1e-3f);
  std::array<double, 3> count{};
  std::array<std::array<double, 12>, 3> acc{};
  const bool color = frame.hasColor();
  for (int i : c.points) {
    const float rel = (-cloud.points[std::size_t(i)][1] - lo) / span;
    const int band = rel >= 0.82f ? 0 : rel >= 0.47f ? 1 : 2;
    count[std::size_t(band)] += 1;
    if (!color) continue;
    const int x = (i % cloud.width) * cloud.step, y = (i / cloud.width) * cloud.step;
    const Rgb8& p = frame.color.at(x, y);
    auto& a = acc[std::size_t(band)];
    a[0] += p.r / 255.0, a[1] += p.g / 255.0, a[2] += p.b / 255.0;
    const double s = double(p.r) + p.g + p.b + 1e-9;
    const int cr = std::min(2, int(3 * p.r / s * 1.5)), cg = std::min(2, int(3 * p.g / s * 1.5));
    a[std::size_t(3 + cr * 3 + cg)] += 1;
  }
  for (std::size_t b = 0; b < 3; ++b)
    for (std::size_t k = 0; k < 12; ++k)
      f[b * 12 + k] = count[b] > 0 ? float(acc[b][k] / count[b]) : 0.0f;
  const double n = double(c.points.size());
  f[36] = c.topHeightM;
  f[37] = c.widthM;
  f[38] = c.max[2] - c.min[2];
  f[39] = float(count[0] / n);
  f[40] = float(count[2] / n);
  return f;
}

Tracker::Tracker() : Tracker(Parameters{}) {}
Tracker::Tracker(Parameters p) : p_(p) {}

void Tracker::reset() {
  tracks_.clear();
  nextId_ = 1;
  counts_ = {};
  ground_.reset();
}

float Tracker::groundDistance(const Vec3& a, const Vec3& b) const {
  Vec3 d{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  if (ground_) {
    const Vec3& n = ground_->normal;
    const float k = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    d = {d[0] - n[0] * k, d[1] - n[1] * k, d[2] - n[2] * k};
  } else {
    d[1] = 0;  // the camera's vertical stands in for the ground's normal
  }
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

void Tracker::noteBirthMargin(Track& t, const Candidate& c) const {
  // Not judged by HOG: neutral, neither for nor against the birth.
  t.birthMargins.push_back(c.hogMargin.value_or(p_.birthHogMargin));
  const std::size_t keep = std::size_t(std::max(1, p_.confirmFrames));
  if (t.birthMargins.size() > keep)
    t.birthMargins.erase(t.birthMargins.begin(), t.birthMargins.end() - std::ptrdiff_t(keep));
}

double Tracker::Track::meanBirthMargin() const {
  if (birthMargins.empty()) return 0;
  double sum = 0;
  for (float m : birthMargins) sum += m;
  return sum / double(birthMargins.size());
}

bool Tracker::birthEvidenceHolds(const Track& t) const {
  if (!(p_.birthHogMargin > 0) || t.birthMargins.empty()) return true;
  return t.meanBirthMargin() >= p_.birthHogMargin;
}

void Tracker::confirm(Track& t) {
  t.confirmed = true;
  ++counts_.births;
}

std::vector<AffiliationRegion> Tracker::update(const RgbdFrame& frame,
                                               const LocalizationResult& loc) {
  if (loc.ground) ground_ = loc.ground;
  const auto& people = loc.people;
  std::vector<std::vector<float>> feats;
  feats.reserve(people.size());
  for (const auto& c : people) feats.push_back(appearanceFeatures(frame, loc.cloud, c));

  // Loose gates, tight costs.
  constexpr double kForbidden = 1e6;
  std::vector<std::vector<double>> cost(tracks_.size(),
                                        std::vector<double>(people.size(), kForbidden));
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    const Track& t = tracks_[k];
    const double frames = double(std::max<std::int64_t>(1, frame.index - t.lastFrame));
    const double damp = std::pow(double(p_.velocityDamping), frames - 1);
    const Vec3 pred{float(t.position[0] + t.velocity[0] * frames * damp),
                    float(t.position[1] + t.velocity[1] * frames * damp),
                    float(t.position[2] + t.velocity[2] * frames * damp)};
    double gate = p_.looseDistanceM;
    if (t.misses > 0) {
      const double seconds = frames / 30.0;
      gate = std::min(double(p_.reidMaxDistanceM), p_.looseDistanceM + p_.reidSpeedMps * seconds);
    }
    for (std::size_t j = 0; j < people.size(); ++j) {
      const double d = groundDistance(pred, people[j].centroid);
      if (d >= gate) continue;
      const double conf = t.model.confidence(feats[j]);
      if (t.misses > 0 && t.model.trained() && conf < p_.reidMinConfidence) continue;
      // A track seen last frame is preferred to one coming back.
      cost[k][j] = d / gate - p_.appearanceWeight * conf + (t.misses > 0 ? 0.5 : 0.0);
    }
  }
  const std::vector<int> match = assignMinCost(cost, kForbidden);

  std::vector<char> taken(people.size(), 0);
  std::vector<Track> kept;
  std::vector<std::pair<std::size_t, int>> matched;  // (index in kept, candidate)
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    Track& t = tracks_[k];
    const int j = match[k];
    if (j >= 0) {
      taken[std::size_t(j)] = 1;
      const Vec3& c = people[std::size_t(j)].centroid;
      const float frames = float(std::max<std::int64_t>(1, frame.index - t.lastFrame));
      if (t.hits > 0 || t.misses > 0)
        for (int a = 0; a < 3; ++a)
          t.velocity[std::size_t(a)] =
              p_.velocityDamping * (c[std::size_t(a)] - t.position[std::size_t(a)]) / frames;
      if (t.misses > 0 && t.confirmed) ++counts_.reidentified;
      t.position = c;
      t.lastFrame = frame.index;
      t.misses = 0;
      ++t.hits;
      if (!t.confirmed) {
        noteBirthMargin(t, people[std::size_t(j)]);
        if (t.hits >= p_.confirmFrames && birthEvidenceHolds(t)) confirm(t);
      }
      matched.emplace_back(kept.size(), j);
      kept.push_back(std::move(t));
    } else {
      ++t.misses;
      t.hits = 0;
      // A tentative track dies at its first miss; a person may hide a while.
      if (!t.confirmed) continue;
      if (t.misses > p_.maxLostFrames) {
        ++counts_.deaths;
        continue;
      }
      kept.push_back(std::move(t));
    }
  }
  // A candidate inside the box of a nearer confirmed person starts no track.
  auto insideNearerPerson = [&](std::size_t j) {
    if (!(p_.hiddenBirthDepthM > 0)) return false;
    const Candidate& c = people[j];
    for (const auto& [k, i] : matched) {
      if (!kept[k].confirmed) continue;
      const Candidate& front = people[std::size_t(i)];
      const Rect& b = front.box;
      if (c.box.x >= b.x && c.box.y >= b.y && c.box.x + c.box.width <= b.x + b.width &&
          c.box.y + c.box.height <= b.y + b.height &&
          c.centroid[2] - front.centroid[2] >= p_.hiddenBirthDepthM)
        return true;
    }
    return false;
  };
  for (std::size_t j = 0; j < people.size(); ++j) {
    if (taken[j] || insideNearerPerson(j)) continue;
    Track t;
    t.id = nextId_++;
    t.position = people[j].centroid;
    t.lastFrame = frame.index;
    t.hits = 1;
    t.model = OnlineBoostedClassifier(kAppearanceFeatures, p_.appearance);
    noteBirthMargin(t, people[j]);
    // One frame (a single point cloud) has nothing to add to the rejector's judgement.
    if (p_.confirmFrames <= 1) confirm(t);
    matched.emplace_back(kept.size(), int(j));
    kept.push_back(std::move(t));
  }
  tracks_ = std::move(kept);

  // Each person's model learns: its own candidate positive, everyone else's negative.
  for (const auto& [k, j] : matched) {
    Track& t = tracks_[k];
    t.model.update(feats[std::size_t(j)], true);
    for (std::size_t o = 0; o < people.size(); ++o)
      if (int(o) != j) t.model.update(feats[o], false);
  }

  std::vector<AffiliationRegion> out;
  for (const auto& [k, j] : matched) {
    const Track& t = tracks_[k];
    if (!t.confirmed) continue;
    const Candidate& c = people[std::size_t(j)];
    AffiliationRegion r;
    r.id = t.id;
    r.frame = frame.index;
    for (std::size_t a = 0; a < 3; ++a)
      r.center[a] = 0.5f * (c.min[a] + c.max[a]), r.size[a] = c.max[a] - c.min[a];
    r.centroid = c.centroid;
    r.box = c.box;
    r.heightM = loc.ground ? c.topHeightM : 0.0f;
    r.candidate = j;
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(),
            [](const AffiliationRegion& a, const AffiliationRegion& b) { return a.id < b.id; });
  return out;
}

}  // namespace adhuc::tracking
