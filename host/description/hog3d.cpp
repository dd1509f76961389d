#include "adhuc/description/hog3d.hpp"

#include <cmath>
#include <numbers>

#include "adhuc/kernel_abi.h"

namespace adhuc::description {

static_assert(kDescriptorLength == 2 * ADHUC_HOG3D_CELLS * ADHUC_HOG3D_BINS);

const std::array<std::array<std::int32_t, 3>, 20>& icosahedronNormalsQ10() {
  static const auto table = [] {
    // The dodecahedron's 20 vertices: (+-1, +-1, +-1), (0, +-1/phi, +-phi),
    // (+-1/phi, +-phi, 0), (+-phi, 0, +-1/phi); all of norm sqrt(3).
    const double phi = std::numbers::phi, ip = 1.0 / phi, n = std::sqrt(3.0);
    std::array<std::array<double, 3>, 20> v{};
    int i = 0;
    for (int a : {-1, 1})
      for (int b : {-1, 1})
        for (int c : {-1, 1}) v[std::size_t(i++)] = {double(a), double(b), double(c)};
    for (int a : {-1, 1})
      for (int b : {-1, 1}) {
        v[std::size_t(i++)] = {0.0, a * ip, b * phi};
        v[std::size_t(i++)] = {a * ip, b * phi, 0.0};
        v[std::size_t(i++)] = {a * phi, 0.0, b * ip};
      }
    // Antipodal pairs: normal b + 10 = -normal b (the kernel projects on 10
    // and votes both ways); lround is symmetric, so the pairs stay exact.
    std::array<std::array<std::int32_t, 3>, 20> q{};
    std::array<bool, 20> used{};
    std::size_t next = 0;
    for (std::size_t k = 0; k < 20; ++k) {
      if (used[k]) continue;
      for (std::size_t j = 0; j < 20; ++j)
        if (v[j][0] == -v[k][0] && v[j][1] == -v[k][1] && v[j][2] == -v[k][2]) {
          used[k] = used[j] = true;
          for (std::size_t d = 0; d < 3; ++d) {
            q[next][d] = std::int32_t(std::lround(v[k][d] / n * ADHUC_HOG3D_NORMAL_ONE));
            q[next + 10][d] = -q[next][d];
          }
          ++next;
          break;
        }
    }
    return q;
  }();
  return table;
}

std::int32_t neighbourThresholdQ10() {
  return std::int32_t(std::lround(std::sqrt(5.0) / 3.0 * ADHUC_HOG3D_NORMAL_ONE));
}

void Hog3dInput::validate() const {
  for (std::size_t i = 0; i < supports.size(); ++i) {
    const SupportRegion& s = supports[i];
    const std::string where = "HOG3D support " + std::to_string(i) + ": ";
    if (s.side < ADHUC_HOG3D_CELLS_X || s.side > ADHUC_HOG3D_MAX_SIDE)
      throw InvalidArgument(where + "side " + std::to_string(s.side) + " outside [" +
                            std::to_string(ADHUC_HOG3D_CELLS_X) + ", " +
                            std::to_string(ADHUC_HOG3D_MAX_SIDE) + "]");
    if (s.frames < ADHUC_HOG3D_CELLS_T || s.frames > 255)
      throw InvalidArgument(where + std::to_string(s.frames) + " frames");
    if (std::abs(s.x) > 1 << 20 || std::abs(s.y) > 1 << 20)
      throw InvalidArgument(where + "position out of range");
    if (std::isnan(s.window.nearM) || std::isnan(s.window.farM) ||
        !(s.window.nearM < s.window.farM))
      throw InvalidArgument(where + "pass-through window is empty or NaN");
    if (!history.holds(s.firstFrame - 1, s.firstFrame + s.frames))
      throw InvalidArgument(where + "frames " + std::to_string(s.firstFrame - 1) + "-" +
                            std::to_string(s.firstFrame + s.frames) + " are not all held");
  }
}

namespace {

// The masked sample of one channel at (x, y) of frame f: zero outside the
// frame or the support's depth window (the border rule).
std::int32_t masked(const saliency::ChannelFrame& f, bool depthChannel, int x, int y,
                    const saliency::PassThroughWindow& w) {
  if (x < 0 || y < 0 || x >= f.width() || y >= f.height()) return 0;
  if (!w.passes(f.depthM.at(x, y))) return 0;
  return depthChannel ? f.depthCm.at(x, y) : f.intensity.at(x, y);
}

}  // namespace

Image<std::int64_t> hog3dBinningReference(const Hog3dInput& in) {
  in.validate();
  Image<std::int64_t> out(ADHUC_HOG3D_ROW_VALUES, int(in.supports.size()));
  const auto& normals = icosahedronNormalsQ10();
  const std::int32_t threshold = neighbourThresholdQ10();
  for (std::size_t s = 0; s < in.supports.size(); ++s) {
    const SupportRegion& sr = in.supports[s];
    for (int channel = 0; channel < 2; ++channel) {
      if (channel == 0 && !in.history.hasColor()) continue;
      const bool depthChannel = channel == 1;
      for (int ct = 0; ct < ADHUC_HOG3D_CELLS_T; ++ct)
        for (int cy = 0; cy < ADHUC_HOG3D_CELLS_Y; ++cy)
          for (int cx = 0; cx < ADHUC_HOG3D_CELLS_X; ++cx) {
            const int cell = (ct * ADHUC_HOG3D_CELLS_Y + cy) * ADHUC_HOG3D_CELLS_X + cx;
            std::int64_t* values = &out.at(
                channel * ADHUC_HOG3D_CHANNEL_VALUES + cell * ADHUC_HOG3D_CELL_VALUES, int(s));
            // Cell i of n over a length L covers [floor(i L / n), floor((i + 1) L / n)).
            const int t0 = ct * sr.frames / ADHUC_HOG3D_CELLS_T,
                      t1 = (ct + 1) * sr.frames / ADHUC_HOG3D_CELLS_T;
            const int y0 = cy * sr.side / ADHUC_HOG3D_CELLS_Y,
                      y1 = (cy + 1) * sr.side / ADHUC_HOG3D_CELLS_Y;
            const int x0 = cx * sr.side / ADHUC_HOG3D_CELLS_X,
                      x1 = (cx + 1) * sr.side / ADHUC_HOG3D_CELLS_X;
            for (int t = t0; t < t1; ++t) {
              const auto& prev = in.history.at(sr.firstFrame + t - 1);
              const auto& cur = in.history.at(sr.firstFrame + t);
              const auto& next = in.history.at(sr.firstFrame + t + 1);
              for (int y = sr.y + y0; y < sr.y + y1; ++y)
                for (int x = sr.x + x0; x < sr.x + x1; ++x) {
                  const auto& w = sr.window;
                  const std::int32_t gx = masked(cur, depthChannel, x + 1, y, w) -
                                          masked(cur, depthChannel, x - 1, y, w);
                  const std::int32_t gy = masked(cur, depthChannel, x, y + 1, w) -
                                          masked(cur, depthChannel, x, y - 1, w);
                  const std::int32_t gt =
                      masked(next, depthChannel, x, y, w) - masked(prev, depthChannel, x, y, w);
                  if (gx == 0 && gy == 0 && gt == 0) continue;
                  values[ADHUC_HOG3D_BINS] += 1;  // M counts this gradient
                  const std::int32_t magnitude = adhuc_isqrt(gx * gx + gy * gy + gt * gt);
                  for (int b = 0; b < ADHUC_HOG3D_BINS; ++b) {
                    const auto& n = normals[std::size_t(b)];
                    const std::int32_t p =
                        n[0] * gx + n[1] * gy + n[2] * gt - threshold * magnitude;
                    if (p > 0) values[b] += p;
                  }
                }
            }
          }
    }
  }
  return out;
}

// eq. (12)
std::vector<float> normalizeDescriptor(std::span<const std::int64_t> row) {
  if (row.size() != std::size_t(ADHUC_HOG3D_ROW_VALUES))
    throw InvalidArgument("HOG3D: a row has " + std::to_string(row.size()) + " values, expected " +
                          std::to_string(ADHUC_HOG3D_ROW_VALUES));
  std::vector<float> d(std::size_t(kDescriptorLength), 0.0f);
  for (int channel = 0; channel < 2; ++channel) {
    const std::int64_t* base = row.data() + channel * ADHUC_HOG3D_CHANNEL_VALUES;
    std::int64_t m = 0;
    for (int c = 0; c < ADHUC_HOG3D_CELLS; ++c)
      m += base[c * ADHUC_HOG3D_CELL_VALUES + ADHUC_HOG3D_BINS];
    if (m == 0) continue;
    const double scale = 1.0 / (double(m) * ADHUC_HOG3D_NORMAL_ONE);
    for (int c = 0; c < ADHUC_HOG3D_CELLS; ++c)
      for (int b = 0; b < ADHUC_HOG3D_BINS; ++b)
        d[std::size_t((channel * ADHUC_HOG3D_CELLS + c) * ADHUC_HOG3D_BINS + b)] =
            float(double(base[c * ADHUC_HOG3D_CELL_VALUES + b]) * scale);
  }
  return d;
}

}  // namespace adhuc::description
