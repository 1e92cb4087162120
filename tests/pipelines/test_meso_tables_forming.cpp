/// The forming solver driven by tension tables from the meso virtual tests (the 7 default rays of
/// the coarse plain glass cell, tests/data/tables/meso_plain_coarse_7rays): their cross slopes
/// are not those of one potential. Taken bilinearly as given they make a bias extension diverge
/// (the material gives back more work than it took); through their potential, the scenes'
/// default, the same run goes to its end with its energy balanced.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/config.hpp"
#include "common/errors.hpp"
#include "pipelines/form_output.hpp"

namespace fs = std::filesystem;

namespace {
std::string bias_scene(const std::string& dir, const char* interpolation) {
  nlohmann::json scene = wovenform::common::parse_json_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/bias_extension.json");
  scene["material"]["tables"] = std::string(WOVENFORM_TEST_DATA) + "/tables/meso_plain_coarse_7rays";
  scene["material"]["tension_interpolation"] = interpolation;
  scene["mesh"]["element_size_mm"] = 10;
  scene["solver"]["output_steps"] = 5;
  scene["output"]["xdmf"] = false;
  scene["output"]["png"] = false;
  const std::string path = dir + "/bias_" + interpolation + ".json";
  std::ofstream(path) << scene.dump(2);
  return path;
}
}  // namespace

TEST(MesoTablesForming, BiasExtensionRunsThroughThePotentialAndDivergesWithTheTablesAsGiven) {
  const std::string dir = (fs::temp_directory_path() / "wovenform_test_meso_tables_forming").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto s = wovenform::pipelines::run_form(bias_scene(dir, "potential"), dir + "/potential", 1, true);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_LT(s["energy_balance_rel_error"].get<double>(), 1e-3);  // measured 1.6e-6
  EXPECT_LT(s["kinetic_to_internal_max"].get<double>(), 0.05);  // measured 3e-4
  EXPECT_GT(s["max_shear_angle_deg"].get<double>(), 35.0);      // measured 43.4 (ideal 50 in zone C)
  EXPECT_NE(s["material"].get<std::string>().find("gradient of one potential"), std::string::npos);
  // bilinear as given: the pair does work round closed strain paths (measured: diverged at
  // t = 0.38 s of 1 s, internal energy -16 mJ)
  try {
    wovenform::pipelines::run_form(bias_scene(dir, "bilinear"), dir + "/bilinear", 1, true);
    ADD_FAILURE() << "the bias extension with the meso tables taken bilinearly ran to its end";
  } catch (const wovenform::common::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("internal energy is negative"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
