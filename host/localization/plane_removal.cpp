// Ground and ceiling removal, METHOD.md sec. 1 step 1, with PCL's RANSAC.
// PCL's sample-consensus model and RANSAC directly, the steps
// pcl::SACSegmentation::segment takes with optimized coefficients (PCL 1.13),
// so the library needs pcl_sample_consensus only: pcl_segmentation brings
// pcl_features, pcl_filters and pcl_ml, about 190,000 symbol relocations and
// 0.2 s at the start of every process that links the engine (and pcl_ml its
// own LIBSVM copy; docs/experiments/2026-12-20-ci-time.md).
#include <pcl/console/print.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>

#include <cmath>

#include "adhuc/localization/localizer.hpp"
#include "localization/plane_model.hpp"

namespace adhuc::localization {

namespace {

// RANSAC for a plane within maxTilt of the camera's vertical among `idx`.
std::optional<Plane> fitPlane(const OrganizedCloud& cloud, const std::vector<int>& idx,
                              const PlaneRemoval::Parameters& p) {
  if (int(idx.size()) < p.minInliers) return std::nullopt;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pts->reserve(idx.size());
  for (int i : idx) {
    const Vec3& q = cloud.points[std::size_t(i)];
    pts->push_back({q[0], q[1], q[2]});
  }
  // PCL's model with its fixed seed (repeatable), its inlier loops ours.
  const std::shared_ptr<detail::PlaneModel> model(new detail::PlaneModel(pts));
  model->setAxis(Eigen::Vector3f(0, 1, 0));  // the camera's vertical (y is down)
  model->setEpsAngle(double(p.maxTiltDeg * float(M_PI) / 180.0f));
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, double(p.inlierDistanceM));
  ransac.setMaxIterations(p.iterations);
  if (!ransac.computeModel(0)) return std::nullopt;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coarse(model->getModelSize()), c(model->getModelSize());
  ransac.getModelCoefficients(coarse);
  model->optimizeModelCoefficients(inliers, coarse, c);  // least squares over the inliers
  model->selectWithinDistance(c, double(p.inlierDistanceM), inliers);
  if (int(inliers.size()) < p.minInliers) return std::nullopt;
  Plane pl;
  const float n = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  if (!(n > 0)) return std::nullopt;
  pl.normal = {c[0] / n, c[1] / n, c[2] / n};
  pl.d = c[3] / n;
  if (pl.normal[1] > 0) {  // make the normal point up (-y)
    pl.normal = {-pl.normal[0], -pl.normal[1], -pl.normal[2]};
    pl.d = -pl.d;
  }
  return pl;
}

}  // namespace

PlaneRemoval::PlaneRemoval() : PlaneRemoval(Parameters{}) {}
PlaneRemoval::PlaneRemoval(Parameters p) : p_(p) {}

PlaneRemoval::Result PlaneRemoval::apply(const OrganizedCloud& cloud) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // RANSAC's degenerate-sample notes
  Result r;
  r.removed.assign(cloud.points.size(), 0);
  // Candidates: points below the camera for the ground, above for the
  // ceiling; near last frame's plane first (a moving camera moves it little).
  auto search = [&](std::optional<Plane>& last, bool below) -> std::optional<Plane> {
    std::vector<int> near, side;
    // Every 2nd grid point of every 2nd grid row is plenty for RANSAC
    // (19,200 of a 640x480 frame's 307,200 pixels).
    for (int v = 0; v < cloud.height; v += 2)
      for (int u = 0; u < cloud.width; u += 2) {
        const std::size_t i = std::size_t(v) * std::size_t(cloud.width) + std::size_t(u);
        const Vec3& q = cloud.points[i];
        if (q[2] <= 0) continue;
        if (below ? q[1] > 0.3f : q[1] < -0.3f) side.push_back(int(i));
        if (last && std::abs(last->distance(q)) < p_.trackDistanceM) near.push_back(int(i));
      }
    std::optional<Plane> found = last ? fitPlane(cloud, near, p_) : std::nullopt;
    // A plane not in view last frame is searched for afresh only every
    // rescanFrames frames: a fruitless search runs every RANSAC iteration.
    if (!found && (last || calls_ % std::max(1, p_.rescanFrames) == 0))
      found = fitPlane(cloud, side, p_);
    // A ground below the camera (camera 0.2-3 m above it), a ceiling above it.
    if (found && (below ? !(found->d > 0.2f && found->d < 3.0f) : !(found->d < -0.3f)))
      found.reset();
    last = found;
    return found;
  };
  r.ground = search(lastGround_, true);
  r.ceiling = search(lastCeiling_, false);
  ++calls_;
  // On a plane or beyond it (below the ground, above the ceiling); one pass
  // per plane, branch-free.
  const std::size_t n = cloud.points.size();
  const Vec3* const q = cloud.points.data();
  std::uint8_t* const removed = r.removed.data();
  const float t = p_.inlierDistanceM;
  if (r.ground) {
    const Plane g = *r.ground;
    for (std::size_t i = 0; i < n; ++i)
      removed[i] = std::uint8_t(q[i][2] > 0 && g.distance(q[i]) < t);
  }
  if (r.ceiling) {
    const Plane c = *r.ceiling;
    for (std::size_t i = 0; i < n; ++i)
      removed[i] = std::uint8_t(removed[i] | (q[i][2] > 0 && c.distance(q[i]) > -t));
  }
  return r;
}

}  // namespace adhuc::localization
