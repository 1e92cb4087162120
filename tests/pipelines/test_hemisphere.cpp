/// Hemisphere (COMFOR deck tooling plus the shipped scene's blank holder) on a coarse mesh: the
/// fabric is pulled onto the punch and shears along the diagonals as the kinematic drape of the
/// same cap predicts; energy balance and quasi-static kinetic energy.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "common/config.hpp"
#include "common/csv.hpp"
#include "macro/scenes/scene.hpp"
#include "pipelines/drape_output.hpp"
#include "pipelines/form_output.hpp"

namespace fs = std::filesystem;

TEST(Hemisphere, CoarseRunShearsOnTheDiagonalsAsTheDrapePredicts) {
  const std::string dir = (fs::temp_directory_path() / "wovenform_test_hemisphere").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  nlohmann::json scene = wovenform::common::parse_json_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/hemisphere.json");
  scene["mesh"]["element_size_mm"] = 10;
  scene["solver"]["output_steps"] = 4;
  std::ofstream(dir + "/hemi.json") << scene.dump(2);
  const auto s = wovenform::pipelines::run_form(dir + "/hemi.json", dir + "/form", 0, true);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_LT(s["energy_balance_rel_error"].get<double>(), 0.02);
  EXPECT_LT(s["kinetic_to_internal_max"].get<double>(), 0.05);
  // a membrane that folds instead of being pulled onto the punch shears by a fraction of a degree
  const double gmax = s["max_shear_angle_deg"].get<double>();
  EXPECT_GT(gmax, 15.0);

  // the strongly sheared elements (|gamma| > 0.7 max) lie along the diagonals, each quadrant
  // with one sign, the signs alternating round the punch
  const auto mesh = wovenform::macro::load_scene(dir + "/hemi.json").model.mesh;
  const auto e = wovenform::common::read_csv(dir + "/form/elements.csv");
  const auto g = wovenform::common::column_as_double(e, "shear_angle_deg", "elements.csv");
  ASSERT_EQ(g.size(), mesh.quads.size());
  int strong = 0;
  double sign_sum[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < mesh.quads.size(); ++i) {
    if (std::abs(g[i]) < 0.7 * gmax) continue;
    double x = 0, y = 0;
    for (int k : mesh.quads[i]) x += 0.25 * mesh.x0[k].x, y += 0.25 * mesh.x0[k].y;
    const double polar = std::atan2(std::abs(y), std::abs(x)) * 180 / std::numbers::pi;
    EXPECT_NEAR(polar, 45.0, 20.0) << "element " << i << " at (" << x << ", " << y << ") mm, " << g[i] << " deg";
    sign_sum[(x > 0 ? 1 : 0) + (y > 0 ? 2 : 0)] += g[i] > 0 ? 1 : -1;
    ++strong;
  }
  EXPECT_GE(strong, 8);
  EXPECT_GT(sign_sum[0] * sign_sum[3], 0);  // (-,-) and (+,+) alike
  EXPECT_GT(sign_sum[1] * sign_sum[2], 0);
  EXPECT_LT(sign_sum[0] * sign_sum[1], 0);  // the other diagonal opposite

  // against the fishnet drape of the cap on the same punch (no mechanics)
  const auto c = wovenform::pipelines::run_drape(dir + "/hemi.json", dir + "/drape", dir + "/form", true)["compare_form"];
  EXPECT_GT(c["matched_fraction"].get<double>(), 0.95);
  EXPECT_LT(c["rms_diff_deg"].get<double>(), 3.0);
  std::printf("hemisphere (10 mm): %zu elements, max shear %.2f deg (drape %.2f), form - drape RMS %.2f deg, max %.2f deg; "
              "balance %.3g, kinetic/internal %.3g, %.1f s\n",
              g.size(), gmax, c["max_abs_drape_deg"].get<double>(), c["rms_diff_deg"].get<double>(),
              c["max_abs_diff_deg"].get<double>(), s["energy_balance_rel_error"].get<double>(),
              s["kinetic_to_internal_max"].get<double>(), s["wall_time_s"].get<double>());
}
