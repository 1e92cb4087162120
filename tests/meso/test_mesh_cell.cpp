#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/geometry/yarn_geometry.hpp"
#include "meso/mesh/cell_mesh.hpp"

namespace wm = wovenform::meso;

namespace {
std::string weave(const std::string& name) {
  return std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/" + name + ".json";
}
}  // namespace

TEST(CellMesh, TwillDefaultPassesChecks) {
  const auto spec = wm::load_weave(weave("twill22_carbon"));
  const auto g = wm::build_cell_geometry(spec, "twill");
  const auto mesh = wm::build_cell_mesh(g);
  const auto c = wm::check_cell_mesh(mesh, g);
  std::cout << wm::cell_json(mesh, g, c).dump(1) << "\n";
  EXPECT_GT(c.min_scaled_jacobian, 0.2);
  EXPECT_GE(c.min_gap_mm, 0.0);
  EXPECT_LT(c.max_volume_error, 0.01);
  EXPECT_TRUE(c.periodic_complete);
}

TEST(CellMesh, PlainGlassPassesChecks) {
  const auto spec = wm::load_weave(weave("plain_glass"));
  const auto g = wm::build_cell_geometry(spec, "plain");
  const auto mesh = wm::build_cell_mesh(g);
  const auto c = wm::check_cell_mesh(mesh, g);
  std::cout << wm::cell_json(mesh, g, c).dump(1) << "\n";
  EXPECT_GT(c.min_scaled_jacobian, 0.2);
  EXPECT_GE(c.min_gap_mm, 0.0);
  EXPECT_LT(c.max_volume_error, 0.01);
  EXPECT_TRUE(c.periodic_complete);
}
