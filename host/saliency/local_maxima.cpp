#include "adhuc/saliency/local_maxima.hpp"

#include <cmath>

#include "adhuc/kernel_abi.h"

namespace adhuc::saliency {

void LocalMaximaInput::validate() const {
  if (response.width() != std::max(region.width, 0) ||
      response.height() != std::max(region.height, 0))
    throw InvalidArgument("local maxima: response is " + std::to_string(response.width()) + "x" +
                          std::to_string(response.height()) + " but the region is " +
                          region.toString());
  if (!depth.contains(region))
    throw InvalidArgument("local maxima: region " + region.toString() + " is not inside the " +
                          std::to_string(depth.width()) + "x" + std::to_string(depth.height()) +
                          " frame");
  if (std::isnan(surface.nearM) || std::isnan(surface.farM) || !(surface.nearM < surface.farM))
    throw InvalidArgument("local maxima: surface window is empty or NaN");
  if (threshold < 0)
    throw InvalidArgument("local maxima: threshold " + std::to_string(threshold) + " < 0");
  if (radius < 0 || radius > ADHUC_MAX_SUPPRESSION_RADIUS)
    throw InvalidArgument("local maxima: radius " + std::to_string(radius) + " outside [0, " +
                          std::to_string(ADHUC_MAX_SUPPRESSION_RADIUS) + "]");
}

Image<std::uint8_t> localMaximaReference(const LocalMaximaInput& in) {
  in.validate();
  const int w = in.response.width(), h = in.response.height(), r = in.radius;
  Image<std::uint8_t> out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::int64_t v = in.response.at(x, y);
      if (v <= in.threshold || !in.surface.passes(in.depth.at(in.region.x + x, in.region.y + y)))
        continue;
      bool best = true;
      for (int dy = -r; dy <= r && best; ++dy)
        for (int dx = -r; dx <= r && best; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          const std::int64_t q = in.response.at(qx, qy);
          const bool before = dy < 0 || (dy == 0 && dx < 0);  // row-major order
          best = before ? q < v : q <= v;
        }
      out.at(x, y) = best ? 1 : 0;
    }
  return out;
}

}  // namespace adhuc::saliency
