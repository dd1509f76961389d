// eq. (3) taps: the invariants the exact integer filter rests on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "adhuc/kernel_abi.h"
#include "adhuc/saliency/spatial_filter.hpp"

using adhuc::InvalidArgument;
using adhuc::saliency::GaussianTaps;

TEST(GaussianTaps, PaperSigmaHasRadiusFifteenAndSumsToExactlyOne) {
  const GaussianTaps t = GaussianTaps::make(5.0);
  EXPECT_EQ(t.radius, 15);
  ASSERT_EQ(t.q15.size(), 31u);
  EXPECT_EQ(std::accumulate(t.q15.begin(), t.q15.end(), std::int64_t{0}), ADHUC_TAP_ONE);
}

TEST(GaussianTaps, SymmetricNonNegativeAndUnimodalForManySigmas) {
  for (double sigma = 0.2; sigma <= 42.0; sigma *= 1.37) {
    SCOPED_TRACE(sigma);
    const GaussianTaps t = GaussianTaps::make(sigma);
    EXPECT_EQ(t.radius, int(std::ceil(3.0 * sigma)));
    EXPECT_EQ(std::accumulate(t.q15.begin(), t.q15.end(), std::int64_t{0}), ADHUC_TAP_ONE);
    for (int k = 0; k < t.radius; ++k) {
      EXPECT_EQ(t.q15[std::size_t(t.radius - k)], t.q15[std::size_t(t.radius + k)]);
      EXPECT_GE(t.q15[std::size_t(t.radius + k)], t.q15[std::size_t(t.radius + k + 1)]);
      EXPECT_GE(t.q15[std::size_t(t.radius + k + 1)], 0);
    }
  }
}

TEST(GaussianTaps, MatchTheSampledGaussianToWithinRounding) {
  for (const double sigma : {0.3, 1.0, 5.0, 9.7, 16.41, 42.0}) {
    SCOPED_TRACE(sigma);
    const GaussianTaps t = GaussianTaps::make(sigma);
    double sum = 0;
    for (int k = -t.radius; k <= t.radius; ++k) sum += std::exp(-k * k / (2 * sigma * sigma));
    for (int k = -t.radius; k <= t.radius; ++k) {
      const double ideal = std::exp(-k * k / (2 * sigma * sigma)) / sum * ADHUC_TAP_ONE;
      // Largest-remainder rounding: within one unit (the centre, two).
      EXPECT_NEAR(t.q15[std::size_t(k + t.radius)], ideal, k == 0 ? 2.0 : 1.0) << k;
    }
  }
}

TEST(GaussianTaps, RejectsSigmasOutsideTheContract) {
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), 43.0}) {
    EXPECT_THROW(GaussianTaps::make(bad), InvalidArgument) << bad;
  }
}

TEST(GaussianTaps, ValidateCatchesBrokenTables) {
  GaussianTaps t = GaussianTaps::make(2.0);
  t.q15.front() += 1;  // asymmetric, and the sum is off
  EXPECT_THROW(t.validate(), InvalidArgument);
  t = GaussianTaps::make(2.0);
  t.q15.pop_back();
  EXPECT_THROW(t.validate(), InvalidArgument);
}
