// `wovenform meso` and `wovenform run` on bad input: exit 2 with a message naming the file and
// the JSON pointer, before any solve; and a load case that fails (the shear of the coarse plain
// cell jams past 10 deg): exit 3 with its diagnosis, the other cases kept.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "jamming_cell.hpp"
#include <unistd.h>

namespace {
namespace fs = std::filesystem;
/// A scratch directory of the running test's own (ctest runs tests of this file side by side).
std::string tmp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() /
                     ("wovenform_test_meso_" + name + "_" + (info ? info->name() : "x") + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}
int run(const std::string& args, std::string& err_text) {
  const std::string err = tmp_dir("err") + "/stderr.txt";
  const int s = std::system((std::string(WOVENFORM_BINARY) + " --quiet " + args + " 2>" + err).c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  err_text = ss.str();
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}
std::string write_weave(const std::string& dir, const std::function<void(nlohmann::json&)>& edit) {
  std::ifstream in(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json");
  nlohmann::json w = nlohmann::json::parse(in);
  edit(w);
  const std::string p = dir + "/weave.json";
  std::ofstream(p) << w.dump(1);
  return p;
}
}  // namespace

TEST(MesoCommand, KValuesWithoutInfinityAreBadInput) {
  const std::string d = tmp_dir("k");
  const std::string w = write_weave(d, [](nlohmann::json& j) {
    j["virtual_tests"]["k_values"] = {0, 1, 2};
  });
  std::string err;
  EXPECT_EQ(run("meso " + w + " -o " + d + "/out", err), 2);
  EXPECT_NE(err.find("/virtual_tests/k_values"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d + "/out/tables.h5"));
}

TEST(MesoCommand, NegativeFrictionIsBadInput) {
  const std::string d = tmp_dir("mu");
  const std::string w = write_weave(d, [](nlohmann::json& j) { j["contact"]["friction"] = -0.1; });
  std::string err;
  EXPECT_EQ(run("meso " + w + " -o " + d + "/out", err), 2);
  EXPECT_NE(err.find("/contact/friction"), std::string::npos) << err;
}

TEST(MesoCommand, NewtonWithASettlingStepIsBadInput) {
  // The settling step ends at its target tension on the explicit route only.
  const std::string d = tmp_dir("newton_settle");
  const std::string w =
      write_weave(d, [](nlohmann::json& j) { j["virtual_tests"]["method"] = "newton"; });
  std::string err;
  EXPECT_EQ(run("meso " + w + " -o " + d + "/out", err), 2);
  EXPECT_NE(err.find("/virtual_tests/shear_pretension_N_mm"), std::string::npos) << err;
  EXPECT_NE(err.find("newton"), std::string::npos) << err;
}

TEST(MesoCommand, FailingLoadCaseExits3AndKeepsTheOthers) {
  const std::string d = tmp_dir("fail");
  const std::string w = write_weave(d, [](nlohmann::json& j) {
    j["virtual_tests"]["k_values"] = {0, "inf"};
    j["virtual_tests"]["explicit_steps_biaxial"] = 1000;
    j["virtual_tests"]["increments_shear"] = 12;
    j["virtual_tests"]["explicit_steps_shear"] = 12000;
    // The shear jams at 10-15 deg, and the default explicit_shear_when_dynamic "stop" ends the
    // case there.
    wovenform::test::make_jamming_cell(j);
  });
  std::string err;
  ASSERT_EQ(run("meso " + w + " --density coarse -o " + d + "/out", err), 3) << err;
  EXPECT_NE(err.find("load case shear"), std::string::npos) << err;
  EXPECT_NE(err.find("not quasi-static"), std::string::npos) << err;
  EXPECT_EQ(err.find("load case biaxial"), std::string::npos) << err;
  std::ifstream in(d + "/out/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "failed_cases");
  int ok = 0;
  for (const auto& c : s["load_cases"]) {
    EXPECT_TRUE(fs::exists(d + "/out/cases/" + c["name"].get<std::string>() + ".csv"));
    if (c["status"] == "ok") {
      ++ok;
    } else {
      EXPECT_EQ(c["name"], "shear");
      EXPECT_FALSE(c["diagnosis"].get<std::string>().empty());
      EXPECT_GT(c["shear_angle_reached_deg"].get<double>(), 0.0);  // the converged part kept
    }
  }
  EXPECT_EQ(ok, 2);
  EXPECT_FALSE(fs::exists(d + "/out/tables.h5"));  // not a finished set
  EXPECT_TRUE(fs::exists(d + "/out/tables_partial.h5"));
}

TEST(MesoCommand, FlaggedShearGoesPastTheSnapAndMarksItsDynamicRecords) {
  // The same jamming cell as above, with explicit_shear_when_dynamic = "flag": the shear
  // goes on through the snap at 10-15 deg, summary.json marks those records and the table's
  // method says so.
  const std::string d = tmp_dir("flag");
  const std::string w = write_weave(d, [](nlohmann::json& j) {
    j["virtual_tests"]["k_values"] = {0, "inf"};
    j["virtual_tests"]["explicit_steps_biaxial"] = 1000;
    j["virtual_tests"]["increments_shear"] = 12;
    j["virtual_tests"]["shear_max_deg"] = 24;
    j["virtual_tests"]["explicit_steps_shear"] = 4800;
    j["virtual_tests"]["explicit_shear_when_dynamic"] = "flag";
    wovenform::test::make_jamming_cell(j);
  });
  std::string err;
  ASSERT_EQ(run("meso " + w + " --density coarse -o " + d + "/out", err), 0) << err;
  std::ifstream in(d + "/out/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "ok");
  // the weave as the cases ran it: the file's values, the schema's defaults
  EXPECT_EQ(s["effective_input"]["virtual_tests"]["explicit_shear_when_dynamic"], "flag");
  EXPECT_EQ(s["effective_input"]["virtual_tests"]["shear_max_deg"], 24);
  EXPECT_TRUE(s["effective_input"]["virtual_tests"].contains("explicit_hold_fraction"));
  const nlohmann::json* shear = nullptr;
  for (const auto& c : s["load_cases"])
    if (c["name"] == "shear") shear = &c;
  ASSERT_NE(shear, nullptr);
  EXPECT_EQ((*shear)["status"], "ok");
  EXPECT_NEAR((*shear)["shear_angle_reached_deg"].get<double>(), 24.0, 1e-6);
  const auto& recs = (*shear)["records"];
  ASSERT_EQ(recs.size(), (*shear)["increments"].get<std::size_t>());
  int dynamic = 0;
  for (const auto& r : recs) {
    const bool qs = r["quasi_static"];
    const bool over = r["damping_share"].get<double>() > 0.1 || r["kinetic_to_stored"].get<double>() > 0.05;
    if (!qs) {
      EXPECT_TRUE(over) << r.dump();  // flagged for a reason
    }
    if (r["shear_angle_deg"].get<double>() > 4 && r["kinetic_to_stored"].get<double>() > 0.05) {
      EXPECT_FALSE(qs) << r.dump();  // and whenever the kinetic energy is high
    }
    if (!qs) ++dynamic;
  }
  EXPECT_GT(dynamic, 0);
  EXPECT_EQ((*shear)["dynamic_records"].get<int>(), dynamic);
  EXPECT_NE(s["key_results"]["tables_method"].get<std::string>().find("NOT QUASI-STATIC"), std::string::npos);
  // the couple at 20 deg was reached; at 40 and 60 deg the table would only extrapolate
  EXPECT_TRUE(s["key_results"]["C_Nmm_at_20deg"].is_number()) << s["key_results"].dump();
  EXPECT_TRUE(s["key_results"]["C_Nmm_at_40deg"].is_null()) << s["key_results"].dump();
  EXPECT_TRUE(s["key_results"]["C_Nmm_at_60deg"].is_null()) << s["key_results"].dump();
  // what the forming solver will make of the tension tables: how far they are from their
  // potential (two rays: 45.5 N rms of 516 N, measured) and its stiffness at rest, or why it is
  // not usable
  const std::string pot = s["key_results"]["tension_potential"].get<std::string>();
  EXPECT_NE(pot.find("N rms"), std::string::npos) << pot;
  EXPECT_TRUE(pot.find("stiffness at rest") != std::string::npos || pot.find("NOT USABLE") != std::string::npos) << pot;
  EXPECT_TRUE(fs::exists(d + "/out/tables.h5"));
}

TEST(MesoCommand, ShippedWeavesValidateWithMaterialKeys) {
  // The same validation `meso` does: an unknown key or a wrong type would exit 2 here.
  for (const char* name : {"plain_glass", "twill22_carbon", "twill22_glass"}) {
    const std::string d = tmp_dir(name);
    const std::string w = write_weave(d, [&](nlohmann::json& j) {
      std::ifstream in(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/" + name + ".json");
      j = nlohmann::json::parse(in);
      j["virtual_tests"]["k_values"] = {0, "sideways"};  // the only bad value
    });
    std::string err;
    EXPECT_EQ(run("meso " + w + " -o " + d + "/out", err), 2) << name;
    EXPECT_NE(err.find("/virtual_tests/k_values/1"), std::string::npos) << err;
    EXPECT_EQ(err.find("/material"), std::string::npos) << err;
  }
}

TEST(RunCommand, MissingWeaveIsBadInput) {
  const std::string d = tmp_dir("run");
  std::ofstream(d + "/p.json") << R"({"weave": "nowhere.json", "scene": "nowhere_either.json"})";
  std::string err;
  EXPECT_EQ(run("run " + d + "/p.json -o " + d + "/out", err), 2);
  EXPECT_NE(err.find("/weave"), std::string::npos) << err;
}

TEST(RunCommand, UnknownKeyIsBadInput) {
  const std::string d = tmp_dir("run_key");
  std::ofstream(d + "/p.json") << R"({"weave": "a.json", "scene": "b.json", "tabels": 1})";
  std::string err;
  EXPECT_EQ(run("run " + d + "/p.json -o " + d + "/out", err), 2);
  EXPECT_NE(err.find("tabels"), std::string::npos) << err;
}

/// weave -> tables -> picture frame -> comparison in one command, then again: the first run
/// computes the tables into the cache, the second reuses them (same hash: the file is not
/// rewritten). Coarse cell, two rays and a short shear ramp so that it fits in the suite.
TEST(RunCommand, ComputesThenReusesTheCachedTables) {
  const std::string d = tmp_dir("run_cache");
  const std::string src = WOVENFORM_SOURCE_DIR;
  nlohmann::json scene;
  {
    std::ifstream in(src + "/data/scenes/picture_frame.json");
    scene = nlohmann::json::parse(in);
  }
  scene["process"]["frame_mm"] = 100;
  scene["mesh"]["element_size_mm"] = 20;
  // Two rays (k = 0, inf) keep this test short. Read point by point, their tables were far
  // from a potential (the potential nearest to them a saddle at rest) and the scene had to take
  // them as given; from the convex fit of the rays they are stable, and the scene takes them
  // through their potential (the default).
  std::ofstream(d + "/scene.json") << scene.dump(1);
  // The shipped cell as it is (its contact sized by the yarn: the short shear ramp completes).
  const std::string weave = write_weave(d, [](nlohmann::json&) {});
  const nlohmann::json p = {
      {"weave", weave},
      {"scene", d + "/scene.json"},
      {"density", "coarse"},
      {"virtual_tests",
       {{"k_values", {0, "inf"}}, {"explicit_steps_biaxial", 4000}, {"increments_shear", 12},
        {"explicit_steps_shear", 12000}}},
      {"compare", {"cao2008/pf_plain_normalized"}}};
  std::ofstream(d + "/pipeline.json") << p.dump(1);
  std::string err;
  fs::file_time_type stamp;
  for (int pass = 0; pass < 2; ++pass) {
    const std::string out = d + "/out" + std::to_string(pass);
    const int code = run("run " + d + "/pipeline.json -o " + out, err);
    // The picture frame with the meso tables runs to its end (it diverged while the tables
    // were clamped below their grid: a shortened yarn kept its tension).
    ASSERT_EQ(code, 0) << err;
    std::vector<fs::path> cached;
    for (const auto& e : fs::directory_iterator(d + "/cache")) cached.push_back(e.path());
    ASSERT_EQ(cached.size(), 1u);  // one hash, one table set
    const fs::path tables = cached[0] / "tables.h5";
    ASSERT_TRUE(fs::exists(tables));
    std::ifstream in((cached[0] / "summary.json").string());
    const nlohmann::json meso = nlohmann::json::parse(in);
    EXPECT_EQ(meso["status"], "ok");
    EXPECT_EQ(meso["key_results"]["tension_potential"].get<std::string>().find("NOT USABLE"), std::string::npos)
        << meso["key_results"]["tension_potential"];
    if (pass == 0) stamp = fs::last_write_time(tables);
    else EXPECT_EQ(fs::last_write_time(tables), stamp);  // reused, not recomputed
    std::ifstream sin(out + "/summary.json");
    const nlohmann::json s = nlohmann::json::parse(sin);
    EXPECT_EQ(s["tables_reused"].get<bool>(), pass == 1);
    EXPECT_EQ(s["effective_input"]["cache_dir"], "cache");  // the schema's default
    EXPECT_EQ(s["effective_input"]["density"], "coarse");
    EXPECT_TRUE(fs::exists(out + "/compare/compare.json"));
  }
}
