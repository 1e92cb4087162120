// Simulated tests of `wovenform compare --simulate`: the macro picture frame gives back its own
// input C(gamma) (exact answer), and the Eq. 18 normalization inverts Eq. 16.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "common/table_file.hpp"
#include "pipelines/compare/simulated_tests.hpp"
#include "compare_fixtures.hpp"

namespace wovenform::pipelines::compare {
namespace {
namespace fs = std::filesystem;
constexpr double deg = 180.0 / std::numbers::pi;

fs::path temp_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / "wovenform_test_compare_simulated" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CompareSimulated, PictureFrameReproducesItsInputWithinOnePercent) {
  const auto dir = temp_dir("pf");
  const auto t = testing::test_tables(61);  // C(gamma) tabulated beyond the 60 deg of the scene (non-decreasing up to 61)
  fs::create_directories(dir / "tables");
  common::write_tables_csv((dir / "tables").string(), t);
  const SimRun r = run_simulated("picture_frame", (dir / "tables").string(), (dir / "run").string(), 20, 1.0);
  EXPECT_LT(r.summary["kinetic_to_internal_max"].get<double>(), 0.01);
  const auto c = picture_frame_curve(r);
  ASSERT_GT(c.gamma_deg.size(), 10u);
  EXPECT_GT(c.gamma_deg.back(), 55.0);
  const double e = picture_frame_max_rel_error(c, t, 5, 55);
  std::printf("picture frame 20 mm: max relative error over 5-55 deg %.4f %%\n", 100 * e);
  EXPECT_LT(e, 0.01);
  // and against data the comparison runs on the simulated curve
  const auto d = load_dataset("cao2008/pf_plain_normalized", testing::experiments_dir());
  const auto cmp = compare_curve(c.gamma_deg, c.fnorm_N_per_mm, d, "sim");
  EXPECT_GT(cmp.n_overlapping, 0);
}

TEST(CompareSimulated, Eq18InvertsEq16OnASyntheticForce) {
  const double W = 115, H = 230, D = H - W;
  auto cs = [](double g_rad) { return testing::test_fnorm(g_rad * deg) * std::cos(g_rad); };  // N mm / mm^2
  std::vector<double> d, F;
  const double d_end = D * (std::numbers::sqrt2 * std::cos(0.5 * (0.5 * std::numbers::pi - 60 / deg)) - 1);
  for (int i = 0; i <= 600; ++i) {
    const double di = d_end * i / 600.0;
    const double g = bias_extension_ideal_gamma(di, W, H);
    d.push_back(di);
    // Eq. 16 solved for F
    F.push_back(((2 * H - 3 * W) * cs(g) + W * cs(0.5 * g)) / ((H / W - 1) * (std::cos(0.5 * g) - std::sin(0.5 * g))));
  }
  EXPECT_NEAR(bias_extension_ideal_gamma(d_end, W, H) * deg, 60.0, 1e-9);
  EXPECT_NEAR(bias_extension_ideal_gamma(D * (std::numbers::sqrt2 - 1), W, H) * deg, 90.0, 1e-6);
  const auto n = bias_extension_normalize(d, F, W, H);
  ASSERT_GT(n.gamma_deg.size(), 100u);
  EXPECT_GT(n.gamma_deg.back(), 59.0);
  double worst = 0;
  for (std::size_t i = 0; i < n.gamma_deg.size(); ++i) {
    if (n.gamma_deg[i] < 1) continue;
    const double g = n.gamma_deg[i] / deg;
    worst = std::max(worst, std::abs(n.fnorm_N_per_mm[i] * std::cos(g) - cs(g)) / cs(g));
  }
  std::printf("Eq. 18 on a synthetic Eq. 16 force: max relative error of C_s over 1-60 deg %.4f %%\n", 100 * worst);
  EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace wovenform::pipelines::compare
