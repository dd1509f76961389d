// Depth of interest, candidates and the geometric rejectors (METHOD.md
// sections 1-2); decisions in docs/localization.md.
#include "adhuc/localization/localizer.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>

#include "adhuc/localization/hog_rejector.hpp"
#include "localization/candidate_geometry.hpp"

namespace adhuc::localization {

const char* rejectorName(Rejector r) {
  switch (r) {
    case Rejector::TooFewPoints:
      return "too_few_points";
    case Rejector::Height:
      return "height";
    case Rejector::Size:
      return "size";
    case Rejector::SurfaceNormal:
      return "surface_normal";
    case Rejector::Hog:
      return "hog";
  }
  return "?";
}

OrganizedCloud OrganizedCloud::fromFrame(const RgbdFrame& f, int step) {
  if (step < 1) throw InvalidArgument("OrganizedCloud: step must be >= 1");
  OrganizedCloud c;
  c.step = step;
  c.width = (f.depthM.width() + step - 1) / step;
  c.height = (f.depthM.height() + step - 1) / step;
  c.points.assign(std::size_t(c.width) * std::size_t(c.height), Vec3{0, 0, 0});
  const CameraIntrinsics& k = f.camera;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const int x = u * step, y = v * step;
      const float z = f.depthM.at(x, y);
      if (!(z > 0) || !std::isfinite(z)) continue;  // no reading
      c.points[std::size_t(v) * std::size_t(c.width) + std::size_t(u)] = {
          float((x - k.cx) * z / k.fx), float((y - k.cy) * z / k.fy), z};
    }
  return c;
}

DepthOfInterest::DepthOfInterest() : DepthOfInterest(Parameters{}) {}
DepthOfInterest::DepthOfInterest(Parameters p) : p_(p) {}

std::vector<DepthInterval> DepthOfInterest::find(const std::vector<float>& depths) const {
  const int bins = int(std::ceil((p_.maxDepthM - p_.minDepthM) / p_.binM)) + 1;
  std::vector<double> hist(std::size_t(bins), 0.0), density(std::size_t(bins), 0.0);
  for (float z : depths) {
    if (!(z >= p_.minDepthM && z <= p_.maxDepthM)) continue;
    hist[std::size_t(std::lround((z - p_.minDepthM) / p_.binM))] += 1;
  }
  // The Parzen-window density, binned: the histogram convolved with a
  // Gaussian of sigma = bandwidth (to 3 sigma).
  const int r = int(std::ceil(3 * p_.bandwidthM / p_.binM));
  std::vector<double> kernel(std::size_t(2 * r + 1));
  for (int k = -r; k <= r; ++k) {
    const double t = k * p_.binM / p_.bandwidthM;
    kernel[std::size_t(k + r)] = std::exp(-0.5 * t * t);
  }
  for (int i = 0; i < bins; ++i)
    for (int k = -r; k <= r; ++k)
      if (i + k >= 0 && i + k < bins)
        density[std::size_t(i)] += kernel[std::size_t(k + r)] * hist[std::size_t(i + k)];
  std::vector<DepthInterval> out;
  const int within = std::max(1, int(std::lround(p_.bandwidthM / p_.binM)));
  for (int i = 0; i < bins; ++i) {
    const double d = density[std::size_t(i)];
    // A local maximum; plateaus count once, at their first bin.
    const bool left = i == 0 || d > density[std::size_t(i - 1)];
    const bool right = i == bins - 1 || d >= density[std::size_t(i + 1)];
    if (!left || !right || d <= 0) continue;
    double mass = 0;
    for (int k = std::max(0, i - within); k <= std::min(bins - 1, i + within); ++k)
      mass += hist[std::size_t(k)];
    if (mass < p_.minPoints) continue;
    const float c = p_.minDepthM + float(i) * p_.binM;
    out.push_back({c, c - p_.widthM / 2, c + p_.widthM / 2, float(mass)});
  }
  return out;
}

Localizer::Localizer() : Localizer(Parameters{}) {}
Localizer::Localizer(Parameters p)
    : p_(p),
      planes_(p.planes),
      doi_(p.depthOfInterest),
      hog_(p.useHog ? (p.hog ? p.hog : HogModel::simDefault()) : nullptr),
      depthHog_(p.useDepthHog ? (p.depthHog ? p.depthHog : HogModel::simDepthDefault()) : nullptr) {
  if (depthHog_ && depthHog_->window.input != WindowInput::Depth)
    throw InvalidArgument("Localizer: the depth-only rejector " + depthHog_->name +
                          " does not read depth (its window's input is color)");
}

namespace detail {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
float dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Across-the-view direction in the ground plane (the camera's x without its
// vertical part), or the camera's x if there is no ground.
Vec3 lateralAxis(const std::optional<Plane>& ground) {
  Vec3 x{1, 0, 0};
  if (!ground) return x;
  const float k = dot(x, ground->normal);
  Vec3 l = sub(x, {ground->normal[0] * k, ground->normal[1] * k, ground->normal[2] * k});
  const float n = std::sqrt(dot(l, l));
  return n > 1e-6f ? Vec3{l[0] / n, l[1] / n, l[2] / n} : x;
}

void measure(Candidate& c, const OrganizedCloud& cloud, const std::optional<Plane>& ground,
             const Vec3& lateral) {
  c.min = {1e9f, 1e9f, 1e9f}, c.max = {-1e9f, -1e9f, -1e9f};
  double s[3] = {0, 0, 0}, ss[6] = {0, 0, 0, 0, 0, 0};
  float lo = 1e9f, hi = -1e9f, top = -1e9f, lowest = 1e9f;
  // Second moments about the first point (no cancellation for far blobs).
  const Vec3 o = c.points.empty() ? Vec3{0, 0, 0} : cloud.points[std::size_t(c.points[0])];
  int u0 = 1 << 30, v0 = 1 << 30, u1 = -1, v1 = -1;
  const GridRow rowOf(cloud);
  for (int i : c.points) {
    const Vec3& q = cloud.points[std::size_t(i)];
    for (int a = 0; a < 3; ++a)
      c.min[std::size_t(a)] = std::min(c.min[std::size_t(a)], q[std::size_t(a)]),
      c.max[std::size_t(a)] = std::max(c.max[std::size_t(a)], q[std::size_t(a)]),
      s[a] += q[std::size_t(a)];
    const double dx = q[0] - o[0], dy = q[1] - o[1], dz = q[2] - o[2];
    ss[0] += dx * dx, ss[1] += dx * dy, ss[2] += dx * dz, ss[3] += dy * dy, ss[4] += dy * dz,
        ss[5] += dz * dz;
    const float l = dot(q, lateral);
    lo = std::min(lo, l), hi = std::max(hi, l);
    const float h = ground ? ground->distance(q) : -q[1];
    top = std::max(top, h), lowest = std::min(lowest, h);
    const int v = rowOf(i), u = i - v * cloud.width;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const double n = double(c.points.size());
  c.centroid = {float(s[0] / n), float(s[1] / n), float(s[2] / n)};
  c.widthM = hi - lo;
  // Actual height: from the highest point to the ground; without a ground,
  // the blob's own vertical extent (the height rejector is then skipped).
  c.topHeightM = ground ? top : top - lowest;
  c.box = {u0 * cloud.step, v0 * cloud.step, (u1 - u0 + 1) * cloud.step,
           (v1 - v0 + 1) * cloud.step};
  // The covariance, its eigenvalues: smallest over largest is the planarity.
  const double m[3] = {s[0] / n - o[0], s[1] / n - o[1], s[2] / n - o[2]};
  Eigen::Matrix3d cov;
  cov << ss[0] / n - m[0] * m[0], ss[1] / n - m[0] * m[1], ss[2] / n - m[0] * m[2],
      ss[1] / n - m[0] * m[1], ss[3] / n - m[1] * m[1], ss[4] / n - m[1] * m[2],
      ss[2] / n - m[0] * m[2], ss[4] / n - m[1] * m[2], ss[5] / n - m[2] * m[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
  const auto ev = es.eigenvalues();  // ascending
  c.planarity = ev[2] > 0 ? float(std::max(0.0, ev[0]) / ev[2]) : 0.0f;
}

}  // namespace detail

using detail::dot;
using detail::lateralAxis;
using detail::measure;
using detail::sub;

namespace {

// Whether x lies in the box [lo, hi] grown by margin on every side.
bool insideGrown(const Vec3& x, const Vec3& lo, const Vec3& hi, float margin) {
  for (std::size_t k = 0; k < 3; ++k)
    if (!(x[k] >= lo[k] - margin && x[k] <= hi[k] + margin)) return false;
  return true;
}

// The squared distance of two points on the ground plane (the vertical
// extent of a body changes with its pose); without a ground, on the
// camera's horizontal.
float groundDistanceSq(const Vec3& a, const Vec3& b, const std::optional<Plane>& ground) {
  Vec3 d = sub(a, b);
  if (ground) {
    const float k = dot(d, ground->normal);
    d = sub(d, {ground->normal[0] * k, ground->normal[1] * k, ground->normal[2] * k});
  } else {
    d[1] = 0;
  }
  return dot(d, d);
}

// Removes the candidates marked gone, keeping the others' order.
void eraseGone(std::vector<Candidate>& candidates, const std::vector<char>& gone) {
  std::size_t kept = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    if (!gone[c]) {
      if (kept != c) candidates[kept] = std::move(candidates[c]);
      ++kept;
    }
  candidates.resize(kept);
}

// Person-aware merge (docs/localization.md "Parts of a body the last frame
// saw whole"). The generic merge joins pieces whose centroids nearly
// coincide; a person bending forward puts the torso in front of the legs,
// a depth jump at the hips splits them, and the two centroids (torso
// forward, legs behind) lie farther apart than that, while each still lies
// within it of where the whole body was one frame ago. Such pieces join the
// largest of them, nearest first, as long as the body stays no wider than
// one person: people who were one candidate last frame and have stepped
// apart, or who were split at their heads this frame, are not joined back.
// Each piece goes to its nearest last person only.
void mergeAroundLastPeople(const Localizer::Parameters& p, const std::vector<Vec3>& lastPeople,
                           std::vector<Candidate>& candidates, const OrganizedCloud& cloud,
                           const std::optional<Plane>& ground, const Vec3& lateral) {
  if (!(p.lastPersonMergeM > 0) || lastPeople.empty() || candidates.size() < 2) return;
  const float radiusSq = p.lastPersonMergeM * p.lastPersonMergeM;
  std::vector<int> ownerOf(candidates.size(), -1);
  std::vector<float> distSq(candidates.size(), radiusSq);
  for (std::size_t c = 0; c < candidates.size(); ++c)
    for (std::size_t q = 0; q < lastPeople.size(); ++q) {
      const float d = groundDistanceSq(candidates[c].centroid, lastPeople[q], ground);
      if (d < distSq[c]) distSq[c] = d, ownerOf[c] = int(q);
    }
  std::vector<char> gone(candidates.size(), 0);
  for (std::size_t q = 0; q < lastPeople.size(); ++q) {
    std::vector<std::size_t> pieces;
    for (std::size_t c = 0; c < candidates.size(); ++c)
      if (ownerOf[c] == int(q)) pieces.push_back(c);
    if (pieces.size() < 2) continue;
    const auto body = *std::max_element(pieces.begin(), pieces.end(), [&](auto a, auto b) {
      return candidates[a].points.size() < candidates[b].points.size();
    });
    std::sort(pieces.begin(), pieces.end(), [&](auto a, auto b) { return distSq[a] < distSq[b]; });
    for (std::size_t c : pieces) {
      if (c == body) continue;
      Candidate joined = candidates[body];
      joined.points.insert(joined.points.end(), candidates[c].points.begin(),
                           candidates[c].points.end());
      measure(joined, cloud, ground, lateral);
      if (joined.widthM > p.maxPersonWidthM) continue;
      candidates[body] = std::move(joined);
      gone[c] = 1;
    }
  }
  eraseGone(candidates, gone);
}

// Person-aware segmentation (docs/localization.md "Occluders a person
// touches"). A person found in the last frame owns the candidate that holds
// its centroid (within a margin for its motion), and a body reaches no
// farther than bodyDepthM in depth from its centroid: what lies beyond, in
// front or behind, is not that person (a box's front face, joined to the
// body through a top the hands rest on) and is cut off, to be judged alone
// and never merged back. Depth from the centroid alone, not the last
// frame's extent: an extent would let the cut creep a margin a frame along
// the occluder, and would cut off legs stepping out from behind one, which
// lie at the body's depth.
template <typename Reject>
void cutAtBodyDepth(const Localizer::Parameters& p, const std::vector<Vec3>& lastPeople,
                    std::vector<Candidate>& candidates, const OrganizedCloud& cloud,
                    const LocalizationResult& res, const Vec3& lateral, Reject&& reject) {
  if (!(p.bodyDepthM > 0) || lastPeople.empty()) return;
  const float motion = p.bodyMotionM;
  std::vector<Candidate> cutOff;
  for (auto& c : candidates) {
    std::vector<float> owners;  // depths of the last frame's people inside it
    for (const Vec3& q : lastPeople)
      if (insideGrown(q, c.min, c.max, motion)) owners.push_back(q[2]);
    if (owners.empty()) continue;
    const float nearest = *std::min_element(owners.begin(), owners.end());
    Candidate body, front, behind;
    for (int i : c.points) {
      const float z = cloud.points[std::size_t(i)][2];
      bool own = false;
      for (float o : owners) own = own || std::abs(z - o) <= p.bodyDepthM;
      (own ? body : z < nearest ? front : behind).points.push_back(i);
    }
    // Nothing beyond, or too little left to be the person: leave it whole.
    if (body.points.size() == c.points.size() || int(body.points.size()) < p.minPoints) continue;
    for (Candidate* piece : {&front, &behind}) {
      if (piece->points.empty()) continue;
      piece->interval = c.interval;
      if (int(piece->points.size()) < p.minPoints) {
        reject(std::move(*piece), Rejector::TooFewPoints);
        continue;
      }
      measure(*piece, cloud, res.ground, lateral);
      cutOff.push_back(std::move(*piece));
    }
    c.points = std::move(body.points);
    measure(c, cloud, res.ground, lateral);
  }
  for (auto& q : cutOff) candidates.push_back(std::move(q));
}

// Person-aware segmentation, second rule (docs/localization.md "A sudden
// join"): the body-depth cut cannot reach an occluder whose front lies
// within the body's depth, but such an occluder joins the person in one
// frame, and the candidate grows many times over. Then only the points
// within the person's last extent (grown by the motion margin) stay; the
// rest is judged alone.
template <typename LastBody, typename Reject>
void cutSuddenGrowth(const Localizer::Parameters& p, const std::vector<Vec3>& lastPeople,
                     const std::vector<LastBody>& lastBodies, std::vector<Candidate>& candidates,
                     const OrganizedCloud& cloud, const LocalizationResult& res,
                     const Vec3& lateral, Reject&& reject) {
  if (!(p.suddenGrowthFactor > 0) || lastPeople.empty()) return;
  const float motion = p.bodyMotionM;
  std::vector<Candidate> cutOff;
  for (auto& c : candidates) {
    int owner = -1, owners = 0;
    for (std::size_t q = 0; q < lastPeople.size(); ++q)
      if (insideGrown(lastPeople[q], c.min, c.max, motion)) owner = int(q), ++owners;
    if (owners != 1) continue;
    const LastBody& last = lastBodies[std::size_t(owner)];
    if (double(c.points.size()) <= p.suddenGrowthFactor * double(last.points)) continue;
    Candidate body, rest;
    for (int i : c.points)
      (insideGrown(cloud.points[std::size_t(i)], last.min, last.max, motion) ? body : rest)
          .points.push_back(i);
    if (rest.points.empty() || int(body.points.size()) < p.minPoints) continue;
    rest.interval = c.interval;
    if (int(rest.points.size()) < p.minPoints) {
      reject(std::move(rest), Rejector::TooFewPoints);
    } else {
      measure(rest, cloud, res.ground, lateral);
      cutOff.push_back(std::move(rest));
    }
    c.points = std::move(body.points);
    measure(c, cloud, res.ground, lateral);
  }
  for (auto& q : cutOff) candidates.push_back(std::move(q));
}

// Each remaining point joins the depth of interest whose maximum is
// nearest, if within half the interval's width (intervals may overlap).
// Returns, per cloud point, its interval or -1.
std::vector<int> assignToIntervals(const OrganizedCloud& cloud,
                                   const std::vector<std::uint8_t>& removed,
                                   const std::vector<DepthInterval>& intervals, float widthM) {
  std::vector<float> centres;
  for (const auto& d : intervals) centres.push_back(d.centreM);
  const int count = int(centres.size());
  const float* const c = centres.data();
  const std::size_t n = cloud.points.size();
  std::vector<int> doiOf(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const float z = cloud.points[i][2];
    if (!(z > 0) || removed[i]) continue;
    // Intervals come in increasing depth: the nearest centre is one of the
    // two around z (the lower on a tie). A frame has a few: a linear search
    // for the first centre >= z (std::lower_bound's answer).
    int k = 0;
    while (k < count && c[k] < z) ++k;
    if (k == count || (k > 0 && std::abs(z - c[k - 1]) <= std::abs(z - c[k]))) --k;
    if (k >= 0 && std::abs(z - c[k]) <= widthM / 2) doiOf[i] = k;
  }
  return doiOf;
}

// Blob labelling, first pass: union-find over the four neighbours already
// seen (left, and the three above) of each grid point in a depth of
// interest, joined where their depths differ by less than neighbourJumpM
// (+2% of z, the later point's z in scan order). Each set's root is its
// least index and parent[i] <= i; -1: not a point. The sets depend only on
// which points are joined, not on the order of the unions: the left
// neighbour's root is the one just found.
std::vector<int> joinNeighbours(const OrganizedCloud& cloud, const std::vector<int>& doiOf,
                                float neighbourJumpM) {
  std::vector<int> parent(cloud.points.size(), -1);
  int* const P = parent.data();
  const int* const D = doiOf.data();
  const Vec3* const Q = cloud.points.data();
  auto find = [P](int i) {
    while (P[i] != i) {
      P[i] = P[P[i]];  // path halving
      i = P[i];
    }
    return i;
  };
  const int W = cloud.width, H = cloud.height;
  for (int v = 0; v < H; ++v) {
    int leftRoot = -1;  // the root of point (u - 1, v) when it is a point, else -1
    for (int u = 0; u < W; ++u) {
      const int i = v * W + u;
      const int k = D[i];
      if (k < 0) {
        leftRoot = -1;
        continue;
      }
      const float z = Q[i][2];
      const float jump = neighbourJumpM + 0.02f * z;
      int root = i;
      P[i] = i;
      auto join = [&](int b) {  // b: the root of a joined neighbour
        if (b < root)
          P[root] = b, root = b;
        else if (b > root)
          P[b] = root;
      };
      auto joins = [&](int j) { return D[j] == k && !(std::abs(Q[j][2] - z) > jump); };
      if (leftRoot >= 0 && joins(i - 1)) join(leftRoot);
      if (v > 0) {
        const int up = i - W;
        if (u > 0 && joins(up - 1)) join(find(up - 1));
        if (joins(up)) join(find(up));
        if (u + 1 < W && joins(up + 1)) join(find(up + 1));
      }
      leftRoot = root;
    }
  }
  return parent;
}

// Blob labelling, second pass: 8-connected blobs of grid points in one
// depth of interest (joinNeighbours), numbered in scan order, their points
// in scan order. Each point's parent becomes its blob's code, -2 - blob: a
// root is met before the rest of its set (the least index), and a parent
// before its children (parent[i] <= i), so one forward pass codes every
// point; runs of one blob are counted and filled from registers.
std::vector<Candidate> labelBlobs(const OrganizedCloud& cloud, const std::vector<int>& doiOf,
                                  float neighbourJumpM) {
  std::vector<int> parent = joinNeighbours(cloud, doiOf, neighbourJumpM);
  int* const P = parent.data();
  const std::size_t n = parent.size();
  std::vector<Candidate> blobs;
  std::vector<std::size_t> sizes;
  int last = -1;  // the blob of the run of points just counted
  std::size_t run = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (P[i] == -1) continue;
    if (std::size_t(P[i]) == i) {
      P[i] = -2 - int(blobs.size());
      blobs.emplace_back();
      blobs.back().interval = doiOf[i];
      sizes.push_back(0);
    } else {
      P[i] = P[P[i]];
    }
    const int b = -2 - P[i];
    if (b != last) {
      if (last >= 0) sizes[std::size_t(last)] += run;
      last = b, run = 0;
    }
    ++run;
  }
  if (last >= 0) sizes[std::size_t(last)] += run;
  std::vector<int*> next(blobs.size());
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    blobs[b].points.resize(sizes[b]);
    next[b] = blobs[b].points.data();
  }
  last = -1;
  int* at = nullptr;  // where blob `last`'s next point goes
  for (std::size_t i = 0; i < n; ++i) {
    if (P[i] == -1) continue;
    const int b = -2 - P[i];
    if (b != last) {
      if (last >= 0) next[std::size_t(last)] = at;
      last = b, at = next[std::size_t(b)];
    }
    *at++ = int(i);
  }
  return blobs;
}

// A candidate's height profile across the view: per bin of kBin metres
// from its least lateral coordinate `lo`, the height of its highest point
// above the ground and that point's depth.
struct HeightProfile {
  static constexpr float kBin = 0.05f;
  float lo = 1e9f;
  std::vector<float> height, depth;
  float centre(int b) const { return lo + (float(b) + 0.5f) * kBin; }
};

HeightProfile heightProfile(const Candidate& c, const OrganizedCloud& cloud, const Plane& ground,
                            const Vec3& lateral) {
  HeightProfile h;
  for (int i : c.points) h.lo = std::min(h.lo, dot(cloud.points[std::size_t(i)], lateral));
  const int nb = int(c.widthM / HeightProfile::kBin) + 1;
  h.height.assign(std::size_t(nb), -1e9f);
  h.depth.assign(std::size_t(nb), 0.0f);
  for (int i : c.points) {
    const Vec3& q = cloud.points[std::size_t(i)];
    const auto b =
        std::size_t(std::clamp(int((dot(q, lateral) - h.lo) / HeightProfile::kBin), 0, nb - 1));
    if (ground.distance(q) > h.height[b]) h.height[b] = ground.distance(q), h.depth[b] = q[2];
  }
  return h;
}

// Whether bin b of a height profile is a local maximum over +-0.2 m (4
// bins; a plateau counts at its first bin) above half the candidate's
// height.
bool profileMaximum(const std::vector<float>& prof, int b, float topHeightM) {
  const int nb = int(prof.size());
  bool peak = prof[std::size_t(b)] > 0.5f * topHeightM;
  for (int k = std::max(0, b - 4); k <= std::min(nb - 1, b + 4) && peak; ++k)
    peak = k == b || prof[std::size_t(k)] < prof[std::size_t(b)] ||
           (k > b && prof[std::size_t(k)] == prof[std::size_t(b)]);
  return peak;
}

// Head peaks of a height profile across the view (bins of `bin` metres):
// local maxima over +-0.2 m above half the candidate's height; two
// neighbouring peaks are two people only if the profile between them drops
// by at least headProminenceM below both (a neck and shoulders), so that a
// raised or stretched arm is never a head.
std::vector<int> headPeaks(const std::vector<float>& prof, float bin, float topHeightM,
                           float headProminenceM) {
  const int nb = int(prof.size());
  std::vector<int> peaks;
  for (int b = 0; b < nb; ++b) {
    if (!profileMaximum(prof, b, topHeightM)) continue;
    if (!peaks.empty()) {
      const int a = peaks.back();
      float valley = 1e9f;
      for (int k = a + 1; k < b; ++k) valley = std::min(valley, prof[std::size_t(k)]);
      const bool apart =
          (b - a) * bin > 0.2f &&
          valley < std::min(prof[std::size_t(a)], prof[std::size_t(b)]) - headProminenceM;
      if (!apart) {  // one person: keep the higher peak
        if (prof[std::size_t(b)] > prof[std::size_t(a)]) peaks.back() = b;
        continue;
      }
    }
    peaks.push_back(b);
  }
  return peaks;
}

// Head split: a blob wider than one person (maxPersonWidthM) is people side
// by side, split at their heads (headPeaks); each point goes to the nearest
// head across the view, parts of fewer than minPoints points are dropped. A
// plane (a wall, a desk front) is never people side by side, and without a
// ground there is no height to find heads by: those stay whole.
void splitAtHeads(Candidate&& c, const Localizer::Parameters& p, const OrganizedCloud& cloud,
                  const std::optional<Plane>& ground, const Vec3& lateral,
                  std::vector<Candidate>& out) {
  if (c.widthM <= p.maxPersonWidthM || !ground || c.planarity < p.planarityRatio) {
    out.push_back(std::move(c));
    return;
  }
  const HeightProfile prof = heightProfile(c, cloud, *ground, lateral);
  std::vector<float> heads;  // lateral positions of head peaks
  for (int b : headPeaks(prof.height, HeightProfile::kBin, c.topHeightM, p.headProminenceM))
    heads.push_back(prof.centre(b));
  if (heads.size() < 2) {
    out.push_back(std::move(c));
    return;
  }
  std::vector<Candidate> parts(heads.size());
  for (int i : c.points) {
    const float l = dot(cloud.points[std::size_t(i)], lateral);
    std::size_t best = 0;
    for (std::size_t h = 1; h < heads.size(); ++h)
      if (std::abs(l - heads[h]) < std::abs(l - heads[best])) best = h;
    parts[best].points.push_back(i);
  }
  for (auto& part : parts) {
    if (int(part.points.size()) < p.minPoints) continue;
    part.interval = c.interval;
    measure(part, cloud, ground, lateral);
    out.push_back(std::move(part));
  }
}

// Part merging: blobs whose centroids nearly coincide on the ground (within
// mergeDistanceM: a depth jump or an interval edge cut an arm or the legs
// off) join the larger one.
std::vector<Candidate> mergeBodyParts(std::vector<Candidate> split, float mergeDistanceM,
                                      const OrganizedCloud& cloud,
                                      const std::optional<Plane>& ground, const Vec3& lateral) {
  std::sort(split.begin(), split.end(), [](const Candidate& a, const Candidate& b) {
    return a.points.size() > b.points.size();
  });
  std::vector<Candidate> merged;
  for (auto& c : split) {
    Candidate* into = nullptr;
    for (auto& m : merged) {
      if (groundDistanceSq(c.centroid, m.centroid, ground) < mergeDistanceM * mergeDistanceM) {
        into = &m;
        break;
      }
    }
    if (!into) {
      merged.push_back(std::move(c));
      continue;
    }
    into->points.insert(into->points.end(), c.points.begin(), c.points.end());
    measure(*into, cloud, ground, lateral);
  }
  return merged;
}

// Person-wide slices of a candidate (docs/localization.md "Contact cases"):
// around each head of its height profile across the view (bins of 5 cm, a
// maximum over +-0.2 m, above half the candidate's height and
// headProminenceM above all of the profile beyond the slice), highest
// first, at most `tries`, the points within maxPersonWidthM / 2 of it
// across the view and within bodyDepthM of its depth; each with the rest of
// the candidate's points. Neither is measured.
std::vector<std::pair<Candidate, Candidate>> personSlices(const Candidate& c,
                                                          const Localizer::Parameters& p,
                                                          const OrganizedCloud& cloud,
                                                          const Plane& ground, const Vec3& lateral,
                                                          int tries) {
  const HeightProfile h = heightProfile(c, cloud, ground, lateral);
  const std::vector<float>& prof = h.height;
  const int nb = int(prof.size());
  const float bin = HeightProfile::kBin;
  std::vector<int> peaks;
  for (int b = 0; b < nb; ++b) {
    bool peak = profileMaximum(prof, b, c.topHeightM);
    // A head above what it touches: everywhere beyond the slice (more
    // than maxPersonWidthM / 2 across) the candidate is lower by
    // headProminenceM; the flat top of a desk, a screen or a wall is no
    // head.
    for (int k = 0; k < nb && peak; ++k)
      peak = std::abs(float(k - b)) * bin <= p.maxPersonWidthM / 2 ||
             prof[std::size_t(k)] <= prof[std::size_t(b)] - p.headProminenceM;
    if (peak) peaks.push_back(b);
  }
  std::stable_sort(peaks.begin(), peaks.end(),
                   [&](int a, int b) { return prof[std::size_t(a)] > prof[std::size_t(b)]; });
  if (int(peaks.size()) > tries) peaks.resize(std::size_t(tries));
  std::vector<std::pair<Candidate, Candidate>> out;
  for (int b : peaks) {
    const float centre = h.centre(b), z = h.depth[std::size_t(b)];
    Candidate slice, rest;
    for (int i : c.points) {
      const Vec3& q = cloud.points[std::size_t(i)];
      const bool in = std::abs(dot(q, lateral) - centre) <= p.maxPersonWidthM / 2 &&
                      std::abs(q[2] - z) <= p.bodyDepthM;
      (in ? slice : rest).points.push_back(i);
    }
    slice.interval = rest.interval = c.interval;
    out.emplace_back(std::move(slice), std::move(rest));
  }
  return out;
}

// Fragments (docs/localization.md "Fragments of a person"): the appearance
// window is metric and hangs from the ground, so a cut-off arm beside a body
// shows that body and passes for a person. An accepted report with fewer
// than `share` of the points of a larger accepted one, whose centroid lies
// inside the larger's extent grown by `margin` and whose top is no higher
// than the larger's, joins it (the nearest on the ground, largest first).
void absorbFragments(std::vector<Candidate>& people, float share, float margin,
                     const OrganizedCloud& cloud, const std::optional<Plane>& ground,
                     const Vec3& lateral) {
  if (!(share > 0) || people.size() < 2) return;
  std::sort(people.begin(), people.end(), [](const Candidate& a, const Candidate& b) {
    return a.points.size() > b.points.size();
  });
  std::vector<char> gone(people.size(), 0);
  for (std::size_t f = people.size(); f-- > 1;) {
    const Candidate& frag = people[f];
    std::size_t into = f;
    float best = 1e9f;
    for (std::size_t b = 0; b < f; ++b) {
      const Candidate& big = people[b];
      if (gone[b] || double(frag.points.size()) >= share * double(big.points.size()) ||
          frag.topHeightM > big.topHeightM || !insideGrown(frag.centroid, big.min, big.max, margin))
        continue;
      const float d = groundDistanceSq(frag.centroid, big.centroid, ground);
      if (d < best) best = d, into = b;
    }
    if (into == f) continue;
    people[into].points.insert(people[into].points.end(), frag.points.begin(), frag.points.end());
    measure(people[into], cloud, ground, lateral);
    gone[f] = 1;
  }
  eraseGone(people, gone);
}

// The appearance rejector for this frame: the color model, or on a frame
// without color the depth model (null: none). `skip` says why none runs
// ("" when one runs).
const HogModel* appearanceModel(const HogModel* hog, const HogModel* depthHog,
                                const RgbdFrame& frame, const std::optional<Plane>& ground,
                                std::string& skip) {
  const HogModel* m = frame.hasColor() ? hog : depthHog;
  if (!m)
    skip = !frame.hasColor() ? "depth only" : "disabled";
  else if (!ground && m->window.metresTall > 0 && m->window.anchor == WindowAnchor::Ground)
    skip = "no ground";
  else
    skip.clear();
  return skip.empty() ? m : nullptr;
}

// The rejector cascade over a frame's candidates, cheap first (METHOD.md
// sec. 2): height, size, surface normal, appearance; then the person-wide
// slices of refused wide candidates. `lap` times the stages (kStageNames).
struct Cascade {
  const Localizer::Parameters& p;
  const RgbdFrame& frame;
  const OrganizedCloud& cloud;
  LocalizationResult& res;
  const Vec3& lateral;
  const HogModel* appearance;  // null: no appearance stage on this frame
  const HogModel* colorModel;  // whose margins the tracker's birth rule reads
  std::function<void(std::size_t)> lap;

  void reject(Candidate&& c, Rejector r) {
    ++res.rejections[std::size_t(r)];
    res.rejectedBy.push_back(r);
    res.rejected.push_back(std::move(c));
  }

  // Without a ground, the blob's own vertical extent still has to reach a
  // person's least height (docs/localization.md "Frames with no floor").
  bool heightOk(const Candidate& c) const {
    return res.ground ? c.topHeightM >= p.minHeightM && c.topHeightM <= p.maxHeightM
                      : c.topHeightM >= p.minHeightM;
  }

  // A candidate whose window cannot be formed (it projects behind the
  // camera) is not judged by HOG. The tracker's birth margin is in the
  // color model's units: only its margins are passed on.
  bool hogAccepts(Candidate& c) {
    lap(3);
    const Image<Rgb8> window = projectCandidate(frame, cloud, c, res.ground, appearance->window);
    if (!window.empty()) {
      c.hogScore = hogScore(*appearance, window);
      if (appearance == colorModel) c.hogMargin = c.hogScore - appearance->threshold;
    }
    lap(4);
    return window.empty() || c.hogScore >= appearance->threshold;
  }

  std::optional<Rejector> refusal(Candidate& c) {
    if (!heightOk(c)) return Rejector::Height;
    if (c.widthM * c.topHeightM > p.maxSizeM2) return Rejector::Size;
    if (c.planarity < p.planarityRatio) return Rejector::SurfaceNormal;
    if (appearance && !hogAccepts(c)) return Rejector::Hog;
    return std::nullopt;
  }

  // A candidate wider than a person that the size or the appearance
  // rejector refuses may be a person joined to what they touch (a desk, a
  // screen): the first of its person-wide slices the cascade accepts is a
  // person; returned with the rest of the candidate.
  std::optional<std::pair<Candidate, Candidate>> acceptSlice(const Candidate& c) {
    if (!appearance || !res.ground || p.contactSlices < 1 || c.widthM <= p.maxPersonWidthM ||
        c.centroid[2] > p.contactSliceMaxDepthM)
      return std::nullopt;
    for (auto& [slice, rest] : personSlices(c, p, cloud, *res.ground, lateral, p.contactSlices)) {
      if (int(slice.points.size()) < p.minPoints || rest.points.empty()) continue;
      measure(slice, cloud, res.ground, lateral);
      if (!heightOk(slice) || slice.planarity < p.planarityRatio || !hogAccepts(slice)) continue;
      if (int(rest.points.size()) >= p.minPoints) measure(rest, cloud, res.ground, lateral);
      return std::pair{std::move(slice), std::move(rest)};
    }
    return std::nullopt;
  }

  // What is left of a sliced candidate (the desk or the screen, perhaps
  // with a hand) is refused by what refused the whole: neither accepted
  // alone nor sliced again (a slice around a hand above a desk would pass
  // for a person). Then fragments join the bodies they belong to.
  void run(std::vector<Candidate> candidates) {
    std::vector<std::optional<Rejector>> leftOver(candidates.size());
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      Candidate c = std::move(candidates[k]);
      const std::optional<Rejector> refused = leftOver[k] ? leftOver[k] : refusal(c);
      if (!refused) {
        res.people.push_back(std::move(c));
        continue;
      }
      auto sliced = !leftOver[k] && (*refused == Rejector::Size || *refused == Rejector::Hog)
                        ? acceptSlice(c)
                        : std::nullopt;
      if (!sliced) {
        reject(std::move(c), *refused);
        continue;
      }
      res.people.push_back(std::move(sliced->first));
      if (int(sliced->second.points.size()) < p.minPoints)
        reject(std::move(sliced->second), Rejector::TooFewPoints);
      else
        candidates.push_back(std::move(sliced->second)), leftOver.push_back(refused);
    }
    absorbFragments(res.people, p.fragmentShare, p.fragmentMarginM, cloud, res.ground, lateral);
  }
};

}  // namespace

// The whole localizer for one frame, in the paper's order: planes, depths
// of interest, candidates (blob labelling, head split, part merging, the
// person-aware steps), then the rejector cascade, cheap first.
LocalizationResult Localizer::localize(const RgbdFrame& frame) {
  LocalizationResult res;
  using Clock = std::chrono::steady_clock;
  auto mark = Clock::now();
  auto lap = [&](std::size_t stage) {
    const auto now = Clock::now();
    res.stageMs[stage] += std::chrono::duration<double, std::milli>(now - mark).count();
    mark = now;
  };
  OrganizedCloud cloud = OrganizedCloud::fromFrame(frame, p_.gridStep);
  const PlaneRemoval::Result planes = planes_.apply(cloud);
  lap(0);
  res.ground = planes.ground;
  res.ceiling = planes.ceiling;
  res.heightSkipped = !planes.ground;

  std::vector<float> depths;
  depths.reserve(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.points[i][2] > 0 && !planes.removed[i]) depths.push_back(cloud.points[i][2]);
  res.intervals = doi_.find(depths);
  lap(1);

  std::vector<Candidate> blobs = labelBlobs(
      cloud, assignToIntervals(cloud, planes.removed, res.intervals, p_.depthOfInterest.widthM),
      p_.neighbourJumpM);
  const Vec3 lateral = lateralAxis(res.ground);
  auto reject = [&](Candidate&& c, Rejector r) {
    ++res.rejections[std::size_t(r)];
    res.rejectedBy.push_back(r);
    res.rejected.push_back(std::move(c));
  };
  std::vector<Candidate> split;
  for (auto& c : blobs) {
    if (int(c.points.size()) < p_.minPoints) {
      reject(std::move(c), Rejector::TooFewPoints);
      continue;
    }
    measure(c, cloud, res.ground, lateral);
    splitAtHeads(std::move(c), p_, cloud, res.ground, lateral, split);
  }
  std::vector<Candidate> merged =
      mergeBodyParts(std::move(split), p_.mergeDistanceM, cloud, res.ground, lateral);
  mergeAroundLastPeople(p_, lastPeople_, merged, cloud, res.ground, lateral);
  cutAtBodyDepth(p_, lastPeople_, merged, cloud, res, lateral, reject);
  cutSuddenGrowth(p_, lastPeople_, lastBodies_, merged, cloud, res, lateral, reject);
  lap(2);
  const HogModel* appearance =
      appearanceModel(hog_.get(), depthHog_.get(), frame, res.ground, res.hogSkipped);
  Cascade{p_, frame, cloud, res, lateral, appearance, hog_.get(), lap}.run(std::move(merged));
  lap(3);
  // Left to right, so that output order is stable.
  std::sort(res.people.begin(), res.people.end(),
            [](const Candidate& a, const Candidate& b) { return a.box.x < b.box.x; });
  lastPeople_.clear();
  lastBodies_.clear();
  for (const auto& c : res.people) {
    lastPeople_.push_back(c.centroid);
    lastBodies_.push_back({c.min, c.max, c.points.size()});
  }
  res.cloud = std::move(cloud);
  return res;
}

}  // namespace adhuc::localization
