#pragma once
// Measuring candidates, shared by the localizer and the baseline localizer.
#include <optional>

#include "adhuc/localization/localizer.hpp"

namespace adhuc::localization::detail {

Vec3 sub(const Vec3& a, const Vec3& b);
float dot(const Vec3& a, const Vec3& b);
// Across-the-view direction in the ground plane, or the camera's x.
Vec3 lateralAxis(const std::optional<Plane>& ground);
// Centroid, extent, actual height, width, box and planarity of c.points.
void measure(Candidate& c, const OrganizedCloud& cloud, const std::optional<Plane>& ground,
             const Vec3& lateral);

}  // namespace adhuc::localization::detail
