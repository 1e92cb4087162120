#include "common/table1d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/errors.hpp"
#include "common/table2d.hpp"

using namespace wovenform::common;

TEST(Table1D, InterpolatesLinearlyAndExtrapolatesByPolicy) {
  Table1D t(0.0, 0.5, {0.0, 1.0, 4.0}, Outside::clamp, Outside::linear);
  EXPECT_DOUBLE_EQ(t(0.25), 0.5);
  EXPECT_DOUBLE_EQ(t(0.75), 2.5);
  EXPECT_DOUBLE_EQ(t(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(t(1.5), 7.0);  // slope 6 past the end
  EXPECT_DOUBLE_EQ(t.slope(0.75), 6.0);
  EXPECT_DOUBLE_EQ(t.slope(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(t.max_abs_slope(), 6.0);
}

TEST(Table1D, ResampleIsExactOnPiecewiseLinearData) {
  Table1D t = Table1D::resample({0.0, 1.0, 3.0}, {0.0, 2.0, 0.0}, 7, Outside::clamp, Outside::clamp, "t");
  EXPECT_NEAR(t(0.5), 1.0, 1e-12);
  EXPECT_NEAR(t(1.0), 2.0, 1e-12);
  EXPECT_NEAR(t(2.0), 1.0, 1e-12);
  EXPECT_NEAR(t(3.0), 0.0, 1e-12);
}

TEST(Table1D, RejectsBadInput) {
  EXPECT_THROW(Table1D(0, 0, {1, 2}), InputError);
  EXPECT_THROW(Table1D(0, 1, {1}), InputError);
  EXPECT_THROW(Table1D(0, 1, {1, std::nan("")}), InputError);
  EXPECT_THROW(Table1D::resample({0, 2, 1}, {0, 1, 2}, 5, Outside::clamp, Outside::clamp, "t"),
               InputError);
  EXPECT_THROW(check_non_decreasing({0, 2, 1}, "C"), InputError);
  EXPECT_THROW(check_non_negative({0, -1}, "T"), InputError);
}

TEST(Table2D, BilinearIsExactOnBilinearFunction) {
  // z = 1 + 2x + 3y + 4xy on [0,1]x[0,2]
  std::vector<double> z;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 5; ++j) {
      const double x = 0.5 * i, y = 0.5 * j;
      z.push_back(1 + 2 * x + 3 * y + 4 * x * y);
    }
  Table2D t(0, 0.5, 3, 0, 0.5, 5, z, Outside::clamp, Outside::linear);
  EXPECT_NEAR(t(0.3, 1.7), 1 + 0.6 + 5.1 + 4 * 0.51, 1e-12);
  EXPECT_NEAR(t.slope_x(0.3, 1.7), 2 + 4 * 1.7, 1e-12);
  EXPECT_NEAR(t.slope_y(0.3, 1.7), 3 + 4 * 0.3, 1e-12);
  EXPECT_NEAR(t(-1.0, 0.0), 1.0, 1e-12);        // clamped below
  EXPECT_NEAR(t(1.5, 0.0), 1 + 2 * 1.5, 1e-12);  // linear above
  EXPECT_THROW(Table2D(0, 1, 2, 0, 1, 2, {1, 2, 3}, Outside::clamp, Outside::clamp), InputError);
}

TEST(Tables, FourLanesGiveTheScalarLookUps) {
  // points below, inside (on and between grid points), at the last point and above, for each
  // pair of outside policies; a NaN lane stays NaN without disturbing the others
  const std::vector<double> pts = {-0.7, -1e-17, 0.0, 0.2, 0.5, 0.75, 0.999999, 1.0, 1.3, 4.0};
  for (Outside below : {Outside::clamp, Outside::linear})
    for (Outside above : {Outside::clamp, Outside::linear}) {
      const Table1D t(0.0, 0.5, {0.0, 1.0, 4.0}, below, above);
      const Table2D u(0.0, 0.5, 3, -0.2, 0.6, 2, {0, 1, 3, 2, 5, -1}, below, above);
      for (std::size_t a = 0; a + 3 < pts.size(); ++a) {
        const wovenform::Lanes x{pts[a], pts[a + 1], pts[a + 2], pts[a + 3]};
        const wovenform::Lanes y{pts[pts.size() - 1 - a], pts[a], pts[a + 3], pts[(a + 5) % pts.size()]};
        const wovenform::Lanes v = t(x), w = u(x, y);
        for (int l = 0; l < wovenform::lane_count; ++l) {
          EXPECT_NEAR(v[l], t(x[l]), 1e-14) << "Table1D at " << x[l];
          EXPECT_NEAR(w[l], u(x[l], y[l]), 1e-14) << "Table2D at " << x[l] << ", " << y[l];
        }
      }
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const wovenform::Lanes v = t(wovenform::Lanes{0.3, nan, 0.6, 2.0});
      EXPECT_TRUE(std::isnan(v[1]));
      EXPECT_NEAR(v[2], t(0.6), 1e-14);
      const wovenform::Lanes w = u(wovenform::Lanes{0.3, 0.3, nan, 0.2}, wovenform::Lanes{nan, 0.1, 0.1, 0.1});
      EXPECT_TRUE(std::isnan(w[0]));
      EXPECT_TRUE(std::isnan(w[2]));
      EXPECT_NEAR(w[1], u(0.3, 0.1), 1e-14);
    }
}
