/// Error measures: identical data give zero, a known offset gives that offset, the laboratory
/// spread counts what is inside it; the model curves from tables follow FORMULATION.md section 1.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "common/errors.hpp"
#include "compare_fixtures.hpp"
#include "pipelines/compare/comparison.hpp"

namespace wovenform::pipelines::compare {
namespace {

using testing::synthetic_dataset;
using testing::test_fnorm;
using testing::test_tables;

TEST(CompareErrors, IdenticalDataGiveZero) {
  const auto d = synthetic_dataset({{"A", 0.0}});
  const auto c = compare_curve(d.curves[0].x, d.curves[0].y, d);
  ASSERT_EQ(c.curves.size(), 1u);
  EXPECT_TRUE(c.curves[0].overlap);
  EXPECT_EQ(c.curves[0].rms, 0.0);
  EXPECT_EQ(c.curves[0].max_abs, 0.0);
  EXPECT_EQ(c.rms, 0.0);
  EXPECT_NEAR(c.curves[0].x_min, 1, 1e-12);
  EXPECT_NEAR(c.curves[0].x_max, 45, 1e-12);
  EXPECT_GT(c.curves[0].n, 400);  // 0.1 deg grid over 44 deg
}

TEST(CompareErrors, KnownOffsetGivesThatError) {
  const auto d = synthetic_dataset({{"A", 0.0}, {"B", 0.0}});
  auto y = d.curves[0].y;
  for (auto& v : y) v += 0.0125;
  const auto c = compare_curve(d.curves[0].x, y, d);
  for (const auto& e : c.curves) {
    EXPECT_NEAR(e.rms, 0.0125, 1e-12) << e.label;
    EXPECT_NEAR(e.max_abs, 0.0125, 1e-12) << e.label;
    EXPECT_NEAR(e.mean, 0.0125, 1e-12) << e.label;  // the model is above
  }
  EXPECT_NEAR(c.rms, 0.0125, 1e-12);
  EXPECT_NEAR(c.max_abs, 0.0125, 1e-12);
}

TEST(CompareErrors, ErrorsAreOnTheCommonRangeOnly) {
  // Model from 20 to 30 deg on a curve over 1..45 deg: the rest of the curve does not count.
  const auto d = synthetic_dataset({{"A", 0.0}});
  std::vector<double> x, y;
  for (double g = 20; g <= 30 + 1e-9; g += 0.5) {
    x.push_back(g);
    y.push_back(test_fnorm(g) - 0.003);
  }
  const auto c = compare_curve(x, y, d);
  EXPECT_NEAR(c.curves[0].x_min, 20, 1e-12);
  EXPECT_NEAR(c.curves[0].x_max, 30, 1e-12);
  // Both are piecewise linear in different points; the curvature term is below 1e-4 N/mm.
  EXPECT_NEAR(c.curves[0].rms, 0.003, 1e-4);
  EXPECT_NEAR(c.curves[0].mean, -0.003, 1e-4);
}

TEST(CompareErrors, SpreadBetweenLaboratories) {
  // Labs at -0.01 and +0.01 around the model's own curve: inside everywhere; outside when shifted.
  const auto d = synthetic_dataset({{"low", -0.01}, {"high", 0.01}});
  std::vector<double> x, y;
  for (double g = 0; g <= 50; g += 0.25) {
    x.push_back(g);
    y.push_back(test_fnorm(g));
  }
  const auto inside = compare_curve(x, y, d);
  ASSERT_TRUE(inside.spread.available);
  EXPECT_NEAR(inside.spread.x.front(), 1, 0.11);
  EXPECT_NEAR(inside.spread.x.back(), 45, 0.11);
  EXPECT_DOUBLE_EQ(inside.spread.fraction_inside, 1.0);
  for (auto& v : y) v += 0.02;
  const auto above = compare_curve(x, y, d);
  EXPECT_DOUBLE_EQ(above.spread.fraction_inside, 0.0);
  // Above the band from 20 deg on only: shift the model there.
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = test_fnorm(x[i]) + (x[i] >= 20 ? 0.02 : 0.0);
  const auto part = compare_curve(x, y, d);
  EXPECT_NEAR(part.spread.fraction_inside, 19.0 / 44.0, 0.01);
}

TEST(CompareErrors, OneLaboratoryGivesNoSpread) {
  // Two runs of the same laboratory (as KUL 1st and 3rd) are not a spread between laboratories.
  auto d = synthetic_dataset({{"KUL 1st.", -0.01}, {"KUL 3rd.", 0.01}});
  for (auto& c : d.curves) c.group = "KUL";
  const auto c = compare_curve(d.curves[0].x, d.curves[0].y, d);
  EXPECT_FALSE(c.spread.available);
  EXPECT_FALSE(c.spread.reason.empty());
}

TEST(CompareErrors, BadSimulatedCurvesAreRefused) {
  const auto d = synthetic_dataset({{"A", 0.0}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(compare_curve({0, 10, 20}, {0, nan, 0.1}, d), common::InputError);
  EXPECT_THROW(compare_curve({0, 20, 10}, {0, 0.1, 0.05}, d), common::InputError);  // unsorted
  EXPECT_THROW(compare_curve({0, 10}, {0, 0.1, 0.2}, d), common::InputError);       // lengths
  EXPECT_THROW(compare_curve({0, 0.5, 1.0}, {0, 0.1, 0.2}, d), common::InputError);  // touches at 1 deg only
  try {
    compare_curve({50, 60, 70}, {0.1, 0.2, 0.3}, d);  // data cover 1..45 deg
    ADD_FAILURE() << "no overlap accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("common range"), std::string::npos) << e.what();
  }
  auto fd = d;
  fd.quantity = Quantity::force_displacement;
  fd.y_quantity = "force";
  fd.y_unit = "N";
  EXPECT_THROW(compare_curve(d.curves[0].x, d.curves[0].y, fd), common::InputError);  // wrong quantity
}

TEST(CompareErrors, NormalizedShearForceFromTables) {
  const auto t = test_tables();
  const auto m = model_normalized_shear_force(t);
  ASSERT_GT(m.x.size(), 100u);
  EXPECT_DOUBLE_EQ(m.x.front(), 0);
  EXPECT_DOUBLE_EQ(m.x.back(), 50);
  int at_grid = 0;
  for (std::size_t i = 0; i < m.x.size(); ++i) {  // at the table's grid points (every 1 deg)
    if (std::abs(m.x[i] - std::round(m.x[i])) < 1e-9) {
      EXPECT_NEAR(m.y[i], test_fnorm(m.x[i]), 1e-12) << m.x[i];
      ++at_grid;
    }
  }
  EXPECT_EQ(at_grid, 51);
  // The tables against their own curve: the error is the interpolation error of the table.
  const auto d = synthetic_dataset({{"A", 0.0}});
  const auto c = compare_tables(t, d, "test tables");
  EXPECT_LT(c.curves[0].max_abs, 1e-4);
  auto offset = synthetic_dataset({{"A", -0.02}});
  const auto c2 = compare_tables(t, offset, "test tables");
  EXPECT_NEAR(c2.curves[0].mean, 0.02, 1e-4);
  EXPECT_NEAR(c2.curves[0].rms, 0.02, 1e-4);
}

TEST(CompareErrors, BiasExtensionForceByHandAndByEnergy) {
  const auto t = test_tables(80);
  const double W = 100, H = 300, L0 = H - W, area = 5.2 * 5.2;
  const auto m = model_bias_extension_force(t, W, H, 80, 2000);
  // At d = 0: theta = 45 deg, dg/dd = 2/L0; gamma = 0 where C = 0, so F = 0.
  EXPECT_NEAR(m.x.front(), 0, 1e-12);
  EXPECT_NEAR(m.y.front(), 0, 1e-12);
  // End: zone C at 80 deg.
  EXPECT_NEAR(m.x.back(), std::sqrt(2.0) * L0 * std::cos(5 * std::numbers::pi / 180) - L0, 1e-9);
  // Work of the force = energy stored in zones C and B: int F dd = A_C W(g) + A_B W(g/2), with
  // W(g) = int C/(p1 p2) dg (power balance, Cao 2008 Eq. 14).
  const double a_c = (2 * H * W - 3 * W * W) / 2, a_b = W * W;
  auto energy = [&](double g_rad) {
    double e = 0;
    const int n = 4000;
    for (int k = 0; k < n; ++k) {
      const double g0 = g_rad * k / n, g1 = g_rad * (k + 1) / n;
      e += 0.5 * (t.c_Nmm(g0) + t.c_Nmm(g1)) / area * (g1 - g0);
    }
    return e;
  };
  double work = 0;
  for (std::size_t i = 1; i < m.x.size(); ++i) work += 0.5 * (m.y[i] + m.y[i - 1]) * (m.x[i] - m.x[i - 1]);
  const double g_end = 80 * std::numbers::pi / 180;
  const double stored = a_c * energy(g_end) + a_b * energy(g_end / 2);
  EXPECT_NEAR(work / stored, 1.0, 2e-3);
  EXPECT_THROW(model_bias_extension_force(t, 100, 150), common::InputError);  // H < 2W
}

TEST(CompareErrors, ForceDisplacementDataHaveOneModelPerSpecimen) {
  const auto t = test_tables(80);
  const auto d = load_dataset("cao2008/be_plain_force_displacement", testing::experiments_dir());
  const auto c = compare_tables(t, d, "test tables");
  EXPECT_EQ(c.models.size(), d.curves.size());
  EXPECT_FALSE(c.spread.available);
  EXPECT_GT(c.n_overlapping, 0);
}

TEST(CompareErrors, WarpTensionAlongARatio) {
  const auto t = test_tables();
  const auto m = model_warp_tension(t, 0.5);
  ASSERT_FALSE(m.x.empty());
  EXPECT_NEAR(m.x.back(), 0.02, 1e-12);
  EXPECT_NEAR(m.y.back(), 40, 1e-9);  // 2000 N per unit strain at 0.02
}

}  // namespace
}  // namespace wovenform::pipelines::compare
