#pragma once
// Whether a candidate and a true person are the same (centres within 0.5 m on
// the floor plane, the camera's x and z), for the localizer's tests.
#include "adhuc/frame.hpp"
#include "adhuc/localization/localizer.hpp"

inline bool nearPerson(const adhuc::localization::Candidate& c, const adhuc::PersonTruth& t) {
  const double dx = c.centroid[0] - t.center[0], dz = c.centroid[2] - t.center[2];
  return dx * dx + dz * dz < 0.25;
}
