/// `wovenform form` as a user runs it: outputs and their columns, bad input (exit 2 with the file
/// and the JSON pointer), numerical failure (exit 3 with a diagnosis, the last good state kept).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config.hpp"
#include "common/csv.hpp"
#include "pipelines/form_output.hpp"

namespace {
namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string err;
};

std::string base_dir() { return (fs::temp_directory_path() / "wovenform_test_form").string(); }

RunResult form(const std::string& scene_text, const std::string& name) {
  fs::create_directories(base_dir());
  const std::string scene = base_dir() + "/" + name + ".json", out = base_dir() + "/" + name, err = out + ".err";
  std::ofstream(scene) << scene_text;
  const int s = std::system((std::string(WOVENFORM_BINARY) + " --quiet form " + scene + " -o " + out + " 2>" + err).c_str());
  std::stringstream ss;
  ss << std::ifstream(err).rdbuf();
  return {WEXITSTATUS(s), ss.str()};
}

const char* small_frame = R"({"kind": "picture_frame",
  "material": {"tension": {"linear_N_per_yarn": 1000}, "shear": {"polynomial_Nmm_per_cell": [0.6, 0, 1.0]},
               "warp_spacing_mm": 5, "weft_spacing_mm": 5},
  "mesh": {"element_size_mm": 20}, "process": {"frame_mm": 140},
  "solver": {"duration_s": 0.2, "output_steps": 5}})";
}  // namespace

TEST(FormCommand, WritesEveryOutputWithTheContractColumns) {
  const RunResult r = form(small_frame, "ok");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string out = base_dir() + "/ok";
  for (const char* f : {"summary.json", "history.csv", "elements.csv", "result.xdmf", "result.h5", "shear_angle.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const auto s = wovenform::common::parse_json_file(out + "/summary.json");
  EXPECT_EQ(s["status"], "ok");
  for (const char* k : {"wall_time_s", "steps", "elements", "nodes", "max_shear_angle_deg", "energy_balance_rel_error",
                        "kinetic_to_internal_max", "added_mass_rel", "wrinkle_elements", "wrinkle_area_fraction",
                        "time_step_s", "controlling_element"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_NEAR(s["max_shear_angle_deg"].get<double>(), 60.0, 0.05);
  const auto h = wovenform::common::read_csv(out + "/history.csv");
  for (const char* c : {"time_s", "frame_displacement_mm", "frame_force_N", "internal_energy_mJ", "kinetic_energy_mJ",
                        "external_work_mJ", "contact_work_mJ"})
    EXPECT_NE(std::find(h.columns.begin(), h.columns.end(), c), h.columns.end()) << c;
  EXPECT_EQ(h.rows.size(), 6u);
  const auto e = wovenform::common::read_csv(out + "/elements.csv");
  const std::vector<std::string> cols{"element", "x_mm", "y_mm", "z_mm", "shear_angle_deg", "eps11", "eps22", "t11_N", "t22_N"};
  ASSERT_GE(e.columns.size(), cols.size());
  for (std::size_t i = 0; i < cols.size(); ++i) EXPECT_EQ(e.columns[i], cols[i]);
  EXPECT_EQ(e.rows.size(), 49u);
}

TEST(FormCommand, BadInputExitsTwoNamingFileAndPointer) {
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases{
      {"malformed", R"({"kind": "square_box",)", "line"},
      {"unknown_key", R"({"kind": "square_box", "proces": {}})", "proces"},
      {"missing_key", R"({"kind": "general", "tools": []})", "blank"},
      {"negative", R"({"kind": "square_box", "process": {"stroke_mm": -5}})", "/process/stroke_mm"},
      {"unknown_kind", R"({"kind": "cube"})", "kind"},
      {"missing_tables", R"({"kind": "square_box", "material": {"tables": "no_such_tables"}})", "/material/tables"},
      {"die_smaller_than_punch", R"({"kind": "square_box", "process": {"die_opening_width_mm": 60}})", "/process/die_opening_width_mm"},
      {"tool_inside_blank", R"({"kind": "general", "blank": {"width_mm": 50, "length_mm": 50},
          "material": {"tension": {"linear_N_per_yarn": 1000}, "shear": {"polynomial_Nmm_per_cell": [0.5]}, "warp_spacing_mm": 5, "weft_spacing_mm": 5},
          "tools": [{"name": "ball", "shape": {"kind": "sphere", "center_mm": [0, 0, 5], "radius_mm": 10}}]})", "starts inside the blank"},
  };
  for (const auto& c : cases) {
    const RunResult r = form(c.text, c.name);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.name + ".json"), std::string::npos) << c.name << " message names no file: " << r.err;
    EXPECT_FALSE(fs::exists(base_dir() + "/" + c.name + "/summary.json")) << c.name;
  }
}

TEST(FormCommand, BadTablesExitTwo) {
  // a decreasing shear table and a NaN tension value, as CSV table directories
  for (const std::string bad : {"decreasing", "nan"}) {
    const std::string dir = base_dir() + "/tables_" + bad;
    fs::create_directories(dir);
    std::ofstream(dir + "/tables.json") << R"({"warp_spacing_mm": 5, "weft_spacing_mm": 5})";
    std::ofstream t(dir + "/tension.csv");
    t << "eps_warp,eps_weft,T11_N,T22_N\n0,0,0,0\n0,0.01,0,10\n0.01,0,10,0\n0.01,0.01," << (bad == "nan" ? "nan" : "10") << ",10\n";
    t.close();
    std::ofstream c(dir + "/shear.csv");
    c << "gamma_rad,shear_angle_deg,C_Nmm\n0,0,0\n0.5,28.6," << (bad == "decreasing" ? "-1" : "1") << "\n1,57.3,2\n";
    c.close();
    const RunResult r = form(R"({"kind": "picture_frame", "material": {"tables": ")" + dir + R"("}})", "tables_" + bad + "_scene");
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find(dir), std::string::npos) << r.err;
  }
}

TEST(FormCommand, UnstableStepExitsThreeWithDiagnosisAndKeepsTheLastGoodState) {
  std::string text = small_frame;
  text.replace(text.find("\"duration_s\""), 0, "\"time_step_factor\": 1.9, ");
  const RunResult r = form(text, "unstable");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("diverged at step"), std::string::npos) << r.err;
  const auto s = wovenform::common::parse_json_file(base_dir() + "/unstable/summary.json");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["diagnosis"].get<std::string>().find("critical step"), std::string::npos);
  EXPECT_TRUE(fs::exists(base_dir() + "/unstable/history.csv"));
  EXPECT_TRUE(fs::exists(base_dir() + "/unstable/result.xdmf"));
  EXPECT_FALSE(fs::exists(base_dir() + "/unstable/elements.csv"));
}

// `form SCENE --tables T` runs the scene with T in place of its inline laws, writes the scene it
// ran beside its results, and keeps a tool surface read from a file (named relative to the
// scene) readable from there.
TEST(FormCommand, TablesOptionReplacesTheScenesMaterialAndKeepsItsToolFiles) {
  const std::string dir = base_dir() + "/tables_option";
  fs::remove_all(dir);
  fs::create_directories(dir + "/scenes");
  std::ofstream(dir + "/scenes/frame.json") << small_frame;
  const std::string tables = std::string(WOVENFORM_SOURCE_DIR) + "/data/tables/meso_twill22_glass";
  const std::string cmd = std::string(WOVENFORM_BINARY) + " --quiet form " + dir +
                          "/scenes/frame.json --tables " + tables + " -o " + dir + "/out 2>" +
                          dir + "/err";
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0) << cmd;
  const nlohmann::json ran = wovenform::common::parse_json_file(dir + "/out/scene.json");
  EXPECT_EQ(ran["material"]["tables"], fs::absolute(tables).string());
  EXPECT_FALSE(ran["material"].contains("tension"));
  EXPECT_FALSE(ran["material"].contains("shear"));
  const nlohmann::json summary = wovenform::common::parse_json_file(dir + "/out/summary.json");
  EXPECT_EQ(summary["status"], "ok");

  // a tool surface from a file: absolute in the scene written elsewhere
  nlohmann::json with_file = ran;
  with_file["tools"] = nlohmann::json::array(
      {{{"name", "plate"}, {"shape", {{"kind", "mesh"}, {"file", "../tools/plate.stl"}}}}});
  std::ofstream(dir + "/scenes/with_file.json") << with_file.dump();
  const nlohmann::json moved = wovenform::pipelines::scene_with_tables(dir + "/scenes/with_file.json", tables);
  EXPECT_EQ(moved["tools"][0]["shape"]["file"], (fs::absolute(dir) / "tools/plate.stl").string());

  const std::string missing = std::string(WOVENFORM_BINARY) + " --quiet form " + dir +
                              "/scenes/frame.json --tables " + dir + "/no_such_tables -o " + dir +
                              "/out2 2>" + dir + "/err2";
  EXPECT_EQ(WEXITSTATUS(std::system(missing.c_str())), 2);
}
