#pragma once
// The plane model RANSAC fits in PlaneRemoval (host/localization/plane_removal.cpp).
#include <pcl/point_types.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>

#include <cmath>
#include <vector>

namespace adhuc::localization::detail {

// PCL's perpendicular-plane model with its two per-point loops, the inlier
// count (every RANSAC iteration) and the inlier selection, over the points
// as three contiguous arrays so that they vectorize. The distance is that
// of PCL's portable loops (countWithinDistanceStandard, selectWithinDistance:
// Debian's PCL is built without SSE4.1 or AVX2, whose versions of the count
// add in another order) to the bit: |c . (x, y, z, 1)| in Eigen's order for
// a 4-vector dot, (c0 x + c2 z) + (c1 y + c3), compared with the threshold
// in double. tests/test_localization.cpp compares both with the installed
// PCL on random planes and points near the threshold, so a PCL built
// otherwise fails there. RANSAC draws its samples and keeps its best model
// as before: the same plane, in less time.
class PlaneModel : public pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ> {
 public:
  using Base = pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>;
  explicit PlaneModel(const PointCloudConstPtr& cloud)
      : Base(cloud, /*random=*/false), cloud_(input_.get()), indicesAtStart_(indices_.get()) {
    xs_.reserve(cloud->size()), ys_.reserve(cloud->size()), zs_.reserve(cloud->size());
    for (const auto& q : *cloud) xs_.push_back(q.x), ys_.push_back(q.y), zs_.push_back(q.z);
  }

  std::size_t countWithinDistance(const Eigen::VectorXf& c, const double threshold) const override {
    if (!allPoints()) return Base::countWithinDistance(c, threshold);
    if (!isModelValid(c)) return 0;
    const float a = c[0], b = c[1], cz = c[2], d = c[3];
    const float* x = xs_.data();
    const float* y = ys_.data();
    const float* z = zs_.data();
    const std::size_t n = xs_.size();
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
      count += double(std::abs((a * x[i] + cz * z[i]) + (b * y[i] + d))) < threshold;
    return count;
  }

  void selectWithinDistance(const Eigen::VectorXf& c, const double threshold,
                            pcl::Indices& inliers) override {
    if (!allPoints()) return Base::selectWithinDistance(c, threshold, inliers);
    inliers.clear();
    if (!isModelValid(c)) return;
    error_sqr_dists_.clear();
    const float a = c[0], b = c[1], cz = c[2], d = c[3];
    for (std::size_t i = 0; i < xs_.size(); ++i) {
      const float distance = std::abs((a * xs_[i] + cz * zs_[i]) + (b * ys_[i] + d));
      if (double(distance) < threshold) {
        inliers.push_back(pcl::index_t(i));
        error_sqr_dists_.push_back(double(distance));
      }
    }
  }

 private:
  // The model still over the cloud it was made with and every point of it,
  // in order (nobody set another cloud or other indices): point i is index i.
  bool allPoints() const {
    return input_.get() == cloud_ && indices_.get() == indicesAtStart_ &&
           indices_->size() == xs_.size();
  }
  const void* cloud_;
  const void* indicesAtStart_;
  std::vector<float> xs_, ys_, zs_;
};

}  // namespace adhuc::localization::detail
