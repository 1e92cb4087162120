/// `material.bending` in a scene: a rigidity, Peirce's bending length or a moment-curvature
/// table per yarn family, with its source; bad tables are bad input naming the file and pointer;
/// no `bending`, no hinges.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/config.hpp"
#include "common/errors.hpp"
#include "macro/scenes/scene.hpp"

namespace fs = std::filesystem;
using wovenform::macro::load_scene;

namespace {
std::string scene_with(const nlohmann::json& bending, const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / "wovenform_test_scene_bending").string();
  fs::create_directories(dir);
  nlohmann::json scene = wovenform::common::parse_json_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/hemisphere.json");
  if (!bending.is_null()) scene["material"]["bending"] = bending;
  const std::string path = dir + "/" + name + ".json";
  std::ofstream(path) << scene.dump(2);
  return path;
}
}  // namespace

TEST(SceneBending, RigidityBendingLengthAndTableAreRead) {
  const auto s = load_scene(scene_with({{"warp", {{"bending_length_mm", 50}}},
                                        {"weft", {{"curvature_per_mm", {0, 0.01, 0.1}}, {"moment_N_mm_per_mm", {0, 0.02, 0.05}}}},
                                        {"source", "assumed for the test"}},
                                       "lengths"));
  const auto& b = s.model.material.bending;
  ASSERT_TRUE(b.active());
  // Peirce: B = areal weight x g x c^3, 743 g/m^2 and c = 50 mm
  EXPECT_NEAR(b.warp.rigidity_N_mm, 743e-12 * 9806.65 * 125000, 1e-12);
  EXPECT_NEAR(b.weft.moment(0.005), 0.01, 1e-12);
  EXPECT_NEAR(b.weft.moment(0.055), 0.035, 1e-12);
  EXPECT_NE(s.model.material.description.find("bending: assumed for the test"), std::string::npos);
  const auto r = load_scene(scene_with({{"warp", {{"rigidity_N_mm", 0.4}}}, {"weft", {{"rigidity_N_mm", 0}}}, {"source", "x"}}, "rigid"));
  EXPECT_DOUBLE_EQ(r.model.material.bending.warp.rigidity_N_mm, 0.4);
  EXPECT_FALSE(load_scene(scene_with(nullptr, "none")).model.material.bending.active());
}

TEST(SceneBending, BadLawsAreBadInputWithTheFileAndPointer) {
  const std::string decreasing = scene_with(
      {{"warp", {{"curvature_per_mm", {0, 0.01, 0.1}}, {"moment_N_mm_per_mm", {0, 0.02, 0.01}}}},
       {"weft", {{"rigidity_N_mm", 0.4}}},
       {"source", "x"}},
      "decreasing");
  try {
    load_scene(decreasing);
    FAIL() << "a decreasing moment was accepted";
  } catch (const wovenform::common::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("decreasing.json"), std::string::npos) << m;
    EXPECT_NE(m.find("/material/bending/warp"), std::string::npos) << m;
    EXPECT_NE(m.find("non-decreasing"), std::string::npos) << m;
  }
  // a law and no source, two laws at once, a negative rigidity: the schema says which
  for (const auto& bad : {nlohmann::json{{"warp", {{"rigidity_N_mm", 0.4}}}, {"weft", {{"rigidity_N_mm", 0.4}}}},
                          nlohmann::json{{"warp", {{"rigidity_N_mm", 0.4}, {"bending_length_mm", 40}}},
                                         {"weft", {{"rigidity_N_mm", 0.4}}}, {"source", "x"}},
                          nlohmann::json{{"warp", {{"rigidity_N_mm", -1}}}, {"weft", {{"rigidity_N_mm", 0.4}}}, {"source", "x"}}}) {
    EXPECT_THROW(load_scene(scene_with(bad, "bad")), wovenform::common::InputError) << bad.dump();
  }
}
