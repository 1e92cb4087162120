// `wovenform drape` on scenes: flat and cylindrical moulds (zero shear), the hemisphere (symmetric,
// maximum on the diagonals, inextensible), files, the form comparison, bad input -> exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "common/csv.hpp"
#include "pipelines/drape_output.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
namespace wp = wovenform::pipelines;

namespace {
fs::path tmp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("wovenform_test_drape_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string write_scene(const fs::path& dir, const json& j) {
  const std::string p = (dir / "scene.json").string();
  std::ofstream(p) << j.dump(2);
  return p;
}
json general_scene(const json& shape) {
  return {{"kind", "general"},
          {"material",
           {{"tension", {{"linear_N_per_yarn", 1000}}},
            {"shear", {{"polynomial_Nmm_per_cell", {0.01, 0, 1.0}}}},
            {"warp_spacing_mm", 5},
            {"weft_spacing_mm", 5}}},
          {"mesh", {{"element_size_mm", 4}}},
          {"blank", {{"width_mm", 120}, {"length_mm", 80}}},
          {"tools", {{{"name", "mould"}, {"shape", shape}}}},
          {"drape", {{"tool", "mould"}}}};
}
std::vector<double> column(const std::string& file, const std::string& name) {
  return wovenform::common::column_as_double(wovenform::common::read_csv(file), name, file);
}
int run(const std::string& args) {
  const int rc = std::system(
      (std::string(WOVENFORM_BINARY) + " --quiet " + args + " > /dev/null 2>&1").c_str());
  return WEXITSTATUS(rc);
}
}  // namespace

TEST(DrapeCommand, FlatMouldZeroShearEverywhere) {
  const fs::path d = tmp_dir("flat");
  const auto s = wp::run_drape(
      write_scene(
          d, general_scene({{"kind", "plane"}, {"point_mm", {0, 0, -3}}, {"normal", {0, 0, 1}}})),
      (d / "out").string(), "", true);
  EXPECT_EQ(s["elements"].get<int>(), 30 * 20);  // the whole blank
  EXPECT_LT(s["max_shear_angle_deg"].get<double>(), 1e-9);
  for (double z : column((d / "out/elements.csv").string(), "z_mm"))
    EXPECT_NEAR(z, -3 + 0.6, 1e-9);  // half the 1.2 mm thickness
  for (const char* f : {"summary.json", "elements.csv", "result.xdmf", "result.h5",
                        "shear_angle.png", "locking_exceedance.png"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // the scene as validated, its defaults filled in
  std::ifstream in(d / "out/summary.json");
  const json written = json::parse(in);
  EXPECT_EQ(written["effective_input"]["drape"]["tool"], "mould");
  EXPECT_TRUE(written["effective_input"]["solver"].contains("time_step_factor"));
}

TEST(DrapeCommand, CylinderMouldZeroShear) {
  const fs::path d = tmp_dir("cylinder");
  const auto s = wp::run_drape(write_scene(d, general_scene({{"kind", "cylinder"},
                                                             {"point_mm", {0, 0, -40}},
                                                             {"axis", {1, 0, 0}},
                                                             {"radius_mm", 30}})),
                               (d / "out").string(), "", true);
  EXPECT_GT(s["elements"].get<int>(), 300);
  EXPECT_LT(s["max_shear_angle_deg"].get<double>(), 1e-7);
  EXPECT_LT(s["max_yarn_strain"].get<double>(), 1e-9);
}

TEST(DrapeCommand, HemisphereSymmetricMaxOnDiagonalsAndFormComparison) {
  const fs::path d = tmp_dir("hemisphere");
  const json scene = {
      {"kind", "hemisphere"}, {"mesh", {{"element_size_mm", 5}}}, {"output", {{"xdmf", false}}}};
  const std::string path = write_scene(d, scene);
  const auto s = wp::run_drape(path, (d / "out").string(), "", true);
  const std::string csv = (d / "out/elements.csv").string();
  const auto i = column(csv, "warp_index"), j = column(csv, "weft_index"),
             g = column(csv, "shear_angle_deg");
  std::map<std::pair<int, int>, double> m;
  for (std::size_t k = 0; k < g.size(); ++k)
    m[{static_cast<int>(i[k]), static_cast<int>(j[k])}] = g[k];
  std::size_t k_max = 0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const int a = static_cast<int>(i[k]), b = static_cast<int>(j[k]);
    ASSERT_TRUE(m.count({-a - 1, b}) && m.count({b, a})) << a << " " << b;
    EXPECT_NEAR(m.at({-a - 1, b}), -g[k], 1e-7);  // elements.csv holds 10 digits
    EXPECT_NEAR(m.at({b, a}), g[k], 1e-7);
    if (std::abs(g[k]) > std::abs(g[k_max])) k_max = k;
  }
  // on the diagonal, or next to it where the stroke depth cuts the outermost diagonal cell off
  EXPECT_LE(std::abs(std::abs(2 * i[k_max] + 1) - std::abs(2 * j[k_max] + 1)), 2.0)
      << i[k_max] << " " << j[k_max];
  EXPECT_NEAR(s["max_shear_angle_deg"].get<double>(), std::abs(g[k_max]), 1e-7);
  EXPECT_GT(s["max_shear_angle_deg"].get<double>(), 15.0);
  // the net lies on the punch at the end of the 50 mm stroke, within the stroke depth
  const double pole = s["start_mm"][2].get<double>();
  EXPECT_NEAR(pole, 1.2 + 0.5 - 50 - 0.6, 1e-9);
  for (double z : column(csv, "z_mm")) EXPECT_LE(z, pole + 50 + 1e-9);
  // comparison against a "form" result that is the drape itself: zero difference everywhere
  fs::create_directories(d / "fake_form");
  {
    const auto x = column(csv, "x_mm"), y = column(csv, "y_mm"), z = column(csv, "z_mm");
    wovenform::common::CsvWriter w((d / "fake_form/elements.csv").string(),
                                   {"element", "x_mm", "y_mm", "z_mm", "shear_angle_deg"});
    for (std::size_t k = 0; k < g.size(); ++k)
      w.row({static_cast<double>(k), x[k], y[k], z[k], g[k]});
    w.commit();
  }
  const auto c =
      wp::run_drape(path, (d / "out2").string(), (d / "fake_form").string(), true)["compare_form"];
  EXPECT_EQ(c["matched_by"], "final position");
  EXPECT_EQ(c["matched_cells"], c["drape_cells"]);
  EXPECT_LT(c["max_abs_diff_deg"].get<double>(), 1e-6);
  EXPECT_TRUE(fs::exists(d / "out2/drape_vs_form.png"));
  // and as a report: the table holds the measured differences
  std::ifstream report(d / "out2/report.html");
  ASSERT_TRUE(report.good());
  const std::string html((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Shear angle maps and their difference"), std::string::npos);
  EXPECT_NE(html.find("drape_vs_form.png"), std::string::npos);
}

TEST(DrapeCommand, BadInputExitsTwo) {
  const fs::path d = tmp_dir("bad");
  json j = general_scene({{"kind", "plane"}, {"point_mm", {0, 0, 0}}, {"normal", {0, 0, 1}}});
  j["drape"]["tool"] = "no_such_tool";
  EXPECT_EQ(run("drape " + write_scene(d, j) + " -o " + (d / "o").string()), 2);
  j["drape"] = {{"cell_mm", -1}};
  EXPECT_EQ(run("drape " + write_scene(d, j) + " -o " + (d / "o").string()), 2);
  j["drape"] = {{"unknown_key", 1}};
  EXPECT_EQ(run("drape " + write_scene(d, j) + " -o " + (d / "o").string()), 2);
  j["drape"] = {{"tool", "mould"}, {"start_mm", {0, 0}}};
  EXPECT_EQ(run("drape " + write_scene(d, j) + " -o " + (d / "o").string()), 2);
  j["drape"] = {{"tool", "mould"}};
  const std::string ok = write_scene(d, j);
  EXPECT_EQ(run("drape " + ok + " -o " + (d / "o").string() + " --compare-form " +
                (d / "missing").string()),
            2);
  EXPECT_EQ(run("drape " + (d / "missing.json").string()), 2);
  EXPECT_EQ(run("drape " + ok + " -o " + (d / "o").string()), 0);
}
