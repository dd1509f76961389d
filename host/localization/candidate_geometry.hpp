#pragma once
// Measuring candidates, shared by the localizer and the baseline localizer.
#include <algorithm>
#include <cstdint>
#include <optional>

#include "adhuc/localization/localizer.hpp"

namespace adhuc::localization::detail {

Vec3 sub(const Vec3& a, const Vec3& b);
float dot(const Vec3& a, const Vec3& b);
// A grid index's row, i / width, by one multiply instead of a division:
// (i m) >> 40 with m = floor(2^40 / width) + 1 is exact for i < 2^24 and
// width < 2^16: i m / 2^40 exceeds i / width by i (m width - 2^40) /
// (width 2^40) < 1 / width, which leaves the floor unchanged (the
// fractional part of i / width is at most 1 - 1 / width); larger clouds
// divide.
struct GridRow {
  explicit GridRow(const OrganizedCloud& c)
      : width(c.width),
        m((std::uint64_t(1) << 40) / std::uint64_t(std::max(c.width, 1)) + 1),
        exact(c.points.size() < (std::size_t(1) << 24) && c.width < (1 << 16)) {}
  int operator()(int i) const { return exact ? int((std::uint64_t(i) * m) >> 40) : i / width; }
  int width;
  std::uint64_t m;
  bool exact;
};

// Across-the-view direction in the ground plane, or the camera's x.
Vec3 lateralAxis(const std::optional<Plane>& ground);
// Centroid, extent, actual height, width, box and planarity of c.points.
void measure(Candidate& c, const OrganizedCloud& cloud, const std::optional<Plane>& ground,
             const Vec3& lateral);

}  // namespace adhuc::localization::detail
