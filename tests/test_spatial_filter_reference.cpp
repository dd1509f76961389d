// The CPU reference of eq. (1)-(3) against independent definitions: a direct
// 2D integer convolution, constants, impulses, the pass-through rule and the
// border rule (docs/conventions.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "adhuc/backend.hpp"
#include "adhuc/kernel_abi.h"
#include "adhuc/saliency/spatial_filter.hpp"

using namespace adhuc;
using namespace adhuc::saliency;

namespace {

// The 2D convolution written directly from eq. (1)-(3), one sum per output.
Image<std::int32_t> direct2d(const SpatialFilterInput& in) {
  const int w = in.region.width, h = in.region.height, r = in.taps.radius;
  Image<std::int32_t> out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::int64_t acc = 0;
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) {
          const int xx = x + i, yy = y + j;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;  // outside A_h: zero
          const int fx = in.region.x + xx, fy = in.region.y + yy;
          const float z = in.depth.at(fx, fy);
          const bool pass = z > 0 && z >= in.window.nearM && z < in.window.farM;
          if (pass)
            acc += std::int64_t(in.taps.q15[std::size_t(i + r)]) * in.taps.q15[std::size_t(j + r)] *
                   in.channel.at(fx, fy);
        }
      out.at(x, y) = std::int32_t((acc + (std::int64_t(1) << 21)) >> 22);
    }
  return out;
}

}  // namespace

TEST(SpatialFilterReference, EqualsDirect2dConvolutionOnRandomInputs) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int W = 1 + int(rng() % 40), H = 1 + int(rng() % 30);
    Image<std::uint16_t> c(W, H);
    Image<float> d(W, H);
    for (auto& v : c.pixels()) v = std::uint16_t(rng());
    for (auto& z : d.pixels())
      z = (rng() % 5 == 0) ? 0.0f : float(1.5 + double(rng() % 1000) / 1000.0);
    const Rect region{int(rng() % W), int(rng() % H), 0, 0};
    const Rect r{region.x, region.y, 1 + int(rng() % (W - region.x)),
                 1 + int(rng() % (H - region.y))};
    const GaussianTaps taps = GaussianTaps::make(0.3 + double(rng() % 100) / 10.0);
    const SpatialFilterInput in{c, d, r, PassThroughWindow::around(2.0, 0.25), taps};
    SCOPED_TRACE(r.toString() + " sigma " + std::to_string(taps.sigma));
    const auto ref = spatialFilterReference(in);
    const auto direct = direct2d(in);
    ASSERT_EQ(ref.width(), r.width);
    ASSERT_EQ(ref.height(), r.height);
    for (std::size_t i = 0; i < ref.pixelCount(); ++i)
      ASSERT_EQ(ref.data()[i], direct.data()[i]) << i;
  }
}

TEST(SpatialFilterReference, ConstantImageStaysConstantAwayFromTheRegionBorder) {
  Image<std::uint16_t> c(64, 64, 65535);
  Image<float> d(64, 64, 3.0f);
  const GaussianTaps taps = GaussianTaps::make(5.0);
  const auto out =
      spatialFilterReference({c, d, {0, 0, 64, 64}, PassThroughWindow::around(3.0, 0.25), taps});
  // Taps sum to exactly 2^15, so the interior is exactly 65535 in Q8.
  for (int y = 15; y < 49; ++y)
    for (int x = 15; x < 49; ++x) ASSERT_EQ(out.at(x, y), 65535 * 256) << x << "," << y;
  // At the border half the kernel falls outside the region and counts as zero.
  EXPECT_LT(out.at(0, 32), 65535 * 256 * 6 / 10);
  EXPECT_GT(out.at(0, 32), 65535 * 256 * 4 / 10);
}

TEST(SpatialFilterReference, ImpulseResponseIsTheOuterProductOfTheTaps) {
  Image<std::uint16_t> c(41, 41, 0);
  Image<float> d(41, 41, 2.0f);
  c.at(20, 20) = 1000;
  const GaussianTaps taps = GaussianTaps::make(5.0);
  const auto out =
      spatialFilterReference({c, d, {0, 0, 41, 41}, PassThroughWindow::around(2.0, 0.25), taps});
  for (int y = 0; y < 41; ++y)
    for (int x = 0; x < 41; ++x) {
      const int dx = x - 20, dy = y - 20;
      std::int64_t expect = 0;
      if (std::abs(dx) <= 15 && std::abs(dy) <= 15)
        expect = (1000LL * taps.q15[std::size_t(dx + 15)] * taps.q15[std::size_t(dy + 15)] +
                  (1LL << 21)) >>
                 22;
      ASSERT_EQ(out.at(x, y), expect) << x << "," << y;
    }
}

TEST(SpatialFilterReference, PassThroughIsHalfOpenAndDropsInvalidDepth) {
  const GaussianTaps taps = GaussianTaps::make(0.3);  // radius 1, nearly an identity
  const PassThroughWindow win = PassThroughWindow::around(2.0, 0.25);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float depths[] = {win.nearM,
                          2.0f,
                          std::nextafter(win.farM, 0.0f),  // pass
                          win.farM,
                          std::nextafter(win.nearM, 0.0f),
                          0.0f,
                          nan,
                          inf,
                          -inf};
  const bool passes[] = {true, true, true, false, false, false, false, false, false};
  for (int i = 0; i < 9; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(win.passes(depths[i]), passes[i]);
    Image<std::uint16_t> c(1, 1, 4000);
    Image<float> d(1, 1, depths[i]);
    const auto out = spatialFilterReference({c, d, {0, 0, 1, 1}, win, taps});
    EXPECT_EQ(out.at(0, 0) != 0, passes[i]);
  }
}

TEST(SpatialFilterReference, NothingOutsideTheRegionIsRead) {
  std::mt19937_64 rng(3);
  Image<std::uint16_t> a(50, 40), b(50, 40);
  Image<float> da(50, 40, 2.0f), db(50, 40, 2.0f);
  for (auto& v : a.pixels()) v = std::uint16_t(rng());
  const Rect r{10, 8, 20, 15};
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 50; ++x) {
      const bool inside = x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height;
      b.at(x, y) = inside ? a.at(x, y) : std::uint16_t(rng());
      db.at(x, y) = inside ? 2.0f : std::numeric_limits<float>::quiet_NaN();
    }
  const GaussianTaps taps = GaussianTaps::make(5.0);
  const auto win = PassThroughWindow::around(2.0, 0.25);
  const auto outA = spatialFilterReference({a, da, r, win, taps});
  const auto outB = spatialFilterReference({b, db, r, win, taps});
  for (std::size_t i = 0; i < outA.pixelCount(); ++i) ASSERT_EQ(outA.data()[i], outB.data()[i]);
}

TEST(SpatialFilterReference, EmptyRegionGivesEmptyOutput) {
  Image<std::uint16_t> c(8, 8, 1);
  Image<float> d(8, 8, 2.0f);
  const GaussianTaps taps = GaussianTaps::make(5.0);
  const auto win = PassThroughWindow::around(2.0, 0.25);
  EXPECT_EQ(spatialFilterReference({c, d, {3, 3, 0, 4}, win, taps}).pixelCount(), 0u);
  EXPECT_EQ(spatialFilterReference({c, d, {8, 8, 0, 0}, win, taps}).pixelCount(), 0u);
}

TEST(SpatialFilterReference, ContractViolationsNameTheField) {
  Image<std::uint16_t> c(8, 8);
  Image<float> d(8, 8), small(4, 4);
  const GaussianTaps taps = GaussianTaps::make(5.0);
  const auto win = PassThroughWindow::around(2.0, 0.25);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([&] {
              spatialFilterReference({c, d, {5, 0, 4, 2}, win, taps});
            }).find("region (x=5"),
            std::string::npos);
  EXPECT_NE(message([&] {
              spatialFilterReference({c, d, {-1, 0, 2, 2}, win, taps});
            }).find("region"),
            std::string::npos);
  EXPECT_NE(message([&] {
              spatialFilterReference({c, small, {0, 0, 2, 2}, win, taps});
            }).find("depth is 4x4"),
            std::string::npos);
  EXPECT_NE(message([&] { PassThroughWindow::around(std::nan(""), 0.25); }).find("centre depth"),
            std::string::npos);
  EXPECT_NE(message([&] { PassThroughWindow::around(2.0, 0.0); }).find("delta"), std::string::npos);
}

TEST(SpatialSaliencyFilter, DefaultsAreThePapersAndItRunsThroughABackend) {
  const SpatialSaliencyFilter filter;
  EXPECT_EQ(filter.parameters().sigmaPx, 5.0);
  EXPECT_EQ(filter.parameters().deltaM, 0.25);
  EXPECT_EQ(filter.taps().radius, 15);
  Image<std::uint16_t> c(40, 30, 200);
  Image<float> d(40, 30, 2.5f);
  auto cpu = makeCpuReferenceBackend();
  const auto out = filter.apply(*cpu, c, d, {5, 5, 30, 20}, 2.5);
  const auto expect = spatialFilterReference(
      {c, d, {5, 5, 30, 20}, PassThroughWindow::around(2.5, 0.25), filter.taps()});
  ASSERT_EQ(out.pixelCount(), expect.pixelCount());
  for (std::size_t i = 0; i < out.pixelCount(); ++i) ASSERT_EQ(out.data()[i], expect.data()[i]);
}
