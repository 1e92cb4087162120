#include "common/table1d.hpp"

#include <gtest/gtest.h>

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
