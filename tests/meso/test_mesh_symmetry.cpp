// The warp-weft mirror check of a meshed cell (meso/mesh/mesh_symmetry.hpp), which lets the
// virtual tests take a ray k > 1 as the mirror of the ray 1 / k: true for the shipped plain and
// twill cells (both balanced), false when the families differ or one node is off its mirror
// position; and what run_virtual_tests makes of it.
#include <gtest/gtest.h>

#include <limits>

#include "common/config.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/mesh/mesh_symmetry.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

using namespace wovenform;
using namespace wovenform::meso;

namespace {
const std::string weaves = std::string(WOVENFORM_TEST_DATA) + "/../../data/weaves/";

nlohmann::json weave_doc(const std::string& name) {
  return common::load_validated(weaves + name, common::schema_dir() + "/weave.schema.json");
}
HexMesh coarse_cell(const nlohmann::json& doc) {
  return mesh_cell(with_density(weave_from_json(doc, "weave"), "coarse"), "weave").mesh;
}
}  // namespace

TEST(WarpWeftMirror, TheShippedBalancedCellsAreTheirOwnMirrorImages) {
  EXPECT_TRUE(warp_weft_mirror(coarse_cell(weave_doc("plain_glass.json"))));
  // The 2/2 twill's transposed pattern is the pattern shifted by one yarn.
  EXPECT_TRUE(warp_weft_mirror(coarse_cell(weave_doc("twill22_carbon.json"))));
}

TEST(WarpWeftMirror, UnequalFamiliesOrOneDisplacedNodeAreNot) {
  nlohmann::json doc = weave_doc("plain_glass.json");
  doc["weft"]["thickness_mm"] = 0.5;  // warp 0.6
  EXPECT_FALSE(warp_weft_mirror(coarse_cell(doc)));
  HexMesh mesh = coarse_cell(weave_doc("plain_glass.json"));
  mesh.nodes[mesh.nodes.size() / 2].x() += 1e-4;
  EXPECT_FALSE(warp_weft_mirror(mesh));
}

TEST(WarpWeftMirror, VirtualTestsMirrorTheRaysAboveOneOnlyWhenAsked) {
  const nlohmann::json doc = weave_doc("plain_glass.json");
  const HexMesh mesh = coarse_cell(doc);
  VirtualTestSpec spec = virtual_tests_from_json(doc, "weave");
  spec.k_values = {0, 0.5, 2, 3, std::numeric_limits<double>::infinity()};
  spec.max_strain = 0.002;
  spec.explicit_biaxial.steps = spec.explicit_shear.steps = 200;
  spec.explicit_shear.stop_when_dynamic = false;
  spec.shear_max_rad = 0.02;
  const auto out = run_virtual_tests(mesh, spec, 2);
  ASSERT_EQ(out.size(), 6u);
  EXPECT_EQ(out[2].mirror_of, "biaxial_k0.5");
  EXPECT_EQ(out[4].mirror_of, "biaxial_k0");
  EXPECT_TRUE(out[3].mirror_of.empty());  // 1/3 is not in the list: computed
  EXPECT_GT(out[3].explicit_steps, 0);
  EXPECT_EQ(out[4].explicit_steps, 0);
  ASSERT_EQ(out[4].eps11.size(), out[0].eps22.size());
  for (size_t i = 0; i < out[0].eps11.size(); ++i) {
    EXPECT_EQ(out[4].eps22[i], out[0].eps11[i]);
    EXPECT_EQ(out[4].t11_N[i], out[0].t22_N[i]);
    EXPECT_EQ(out[4].t22_N[i], out[0].t11_N[i]);
  }
  EXPECT_EQ(out[4].to_json().at("mirror_of"), "biaxial_k0");
  spec.mirror_balanced = false;
  spec.k_values = {0, std::numeric_limits<double>::infinity()};
  const auto own = run_virtual_tests(mesh, spec, 2);
  EXPECT_TRUE(own[1].mirror_of.empty());
  EXPECT_GT(own[1].explicit_steps, 0);
}
