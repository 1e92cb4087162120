/// Square box (NUMISHEET'93 tooling) on a coarse mesh: completes, symmetric quadrants for the
/// symmetric 0/90 layup, energy balance and quasi-static kinetic energy.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/config.hpp"
#include "common/csv.hpp"
#include "macro/scenes/scene.hpp"
#include "pipelines/form_output.hpp"

namespace fs = std::filesystem;

TEST(SquareBox, CoarseRunIsSymmetricBalancedAndQuasiStatic) {
  const std::string dir = (fs::temp_directory_path() / "wovenform_test_box").string();
  fs::create_directories(dir);
  nlohmann::json scene = wovenform::common::parse_json_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/square_box.json");
  scene["mesh"]["element_size_mm"] = 5;
  scene["solver"]["output_steps"] = 4;
  std::ofstream(dir + "/box.json") << scene.dump(2);
  const auto s = wovenform::pipelines::run_form(dir + "/box.json", dir + "/out", 0, true);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_LT(s["energy_balance_rel_error"].get<double>(), 0.02);
  EXPECT_LT(s["kinetic_to_internal_max"].get<double>(), 0.05);
  EXPECT_GT(s["max_shear_angle_deg"].get<double>(), 30.0);  // the corners shear

  // quadrants: mean and largest |gamma| of each quadrant; element by element the mirror images
  // differ more, which is printed but not asserted: the wrinkling die corners and the blank's
  // free corners are a bifurcation that round-off decides. Changing the friction from 0.2 to
  // 0.2000001 moves 9 of these 900 elements by more than 3 deg (10 deg at most), all there
  // (wrinkle indicator up to 34 deg), and the mean |change| is 0.45 deg (measured Dec 2026).
  const auto mesh = wovenform::macro::load_scene(dir + "/box.json").model.mesh;
  const auto e = wovenform::common::read_csv(dir + "/out/elements.csv");
  const auto g = wovenform::common::column_as_double(e, "shear_angle_deg", "elements.csv");
  ASSERT_EQ(g.size(), mesh.quads.size() + mesh.tris.size());
  std::map<std::pair<long, long>, std::size_t> at;
  std::vector<std::pair<double, double>> c(mesh.quads.size());
  double mean[4] = {0, 0, 0, 0}, top[4] = {0, 0, 0, 0};
  int count[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < mesh.quads.size(); ++i) {
    double x = 0, y = 0;
    for (int k : mesh.quads[i]) x += 0.25 * mesh.x0[k].x, y += 0.25 * mesh.x0[k].y;
    c[i] = {x, y};
    at[{std::lround(x * 1000), std::lround(y * 1000)}] = i;
    const int q = (x > 0 ? 1 : 0) + (y > 0 ? 2 : 0);
    mean[q] += std::abs(g[i]);
    top[q] = std::max(top[q], std::abs(g[i]));
    ++count[q];
  }
  double spread_mean = 0, spread_top = 0;
  for (int q = 0; q < 4; ++q) {
    ASSERT_GT(count[q], 0);
    mean[q] /= count[q];
  }
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      spread_mean = std::max(spread_mean, std::abs(mean[a] - mean[b]));
      spread_top = std::max(spread_top, std::abs(top[a] - top[b]));
    }
  EXPECT_LT(spread_mean, 0.5) << "quadrant means " << mean[0] << " " << mean[1] << " " << mean[2] << " " << mean[3];
  // the quadrant maxima differ by up to 1.2 deg on this mesh (element-wise up to 6.5 deg), both
  // at the wrinkling corners (above); bounded loosely here
  EXPECT_LT(spread_top, 2.0) << "quadrant maxima " << top[0] << " " << top[1] << " " << top[2] << " " << top[3];
  double worst = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto [x, y] = c[i];
    for (auto [mx, my] : {std::pair{-x, y}, std::pair{x, -y}, std::pair{-x, -y}, std::pair{y, x}}) {
      const auto it = at.find({std::lround(mx * 1000), std::lround(my * 1000)});
      ASSERT_NE(it, at.end()) << "no mirror element of (" << x << ", " << y << ")";
      worst = std::max(worst, std::abs(std::abs(g[i]) - std::abs(g[it->second])));
    }
  }
  std::printf("square box quadrants: mean |gamma| %.3f %.3f %.3f %.3f deg, max %.2f %.2f %.2f %.2f deg; "
              "element-wise mirror difference up to %.2f deg\n", mean[0], mean[1], mean[2], mean[3], top[0], top[1], top[2], top[3], worst);
  std::printf("square box (5 mm): %zu elements, balance %.3g, kinetic/internal %.3g, %.1f s\n",
              g.size(), s["energy_balance_rel_error"].get<double>(), s["kinetic_to_internal_max"].get<double>(),
              s["wall_time_s"].get<double>());
}
