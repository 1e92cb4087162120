/// `wovenform compare`: writes compare.json and report.html; bad data exit 2 with the reason.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config.hpp"
#include "common/table_file.hpp"
#include "compare_fixtures.hpp"

namespace wovenform::pipelines::compare {
namespace {

namespace fs = std::filesystem;

struct Run {
  int code;
  std::string err;
};

Run run(const std::string& args) {
  const auto err = (fs::temp_directory_path() / "wovenform_test_compare_stderr.txt").string();
  const int s = std::system((std::string(WOVENFORM_BINARY) + " --quiet compare " + args + " 2>" + err).c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(s), ss.str()};
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CompareCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    base = (fs::temp_directory_path() / "wovenform_test_compare_cmd").string();
    fs::remove_all(base);
    fs::create_directories(base + "/tables_csv");
    const auto t = testing::test_tables();
    common::write_tables_csv(base + "/tables_csv", t);
    common::write_tables_h5(base + "/tables.h5", t);
  }
  std::string base;
};

TEST_F(CompareCommand, WritesJsonAndReportForCsvAndH5Tables) {
  for (const std::string& tables : {base + "/tables_csv", base + "/tables.h5"}) {
    const std::string out = base + "/out_" + fs::path(tables).filename().string();
    const auto r = run(tables + " --data cao2008/pf_plain_normalized --data cao2008/be_plain_force_displacement -o " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = common::parse_json_file(out + "/compare.json");
    ASSERT_EQ(j["comparisons"].size(), 2u);
    const auto& pf = j["comparisons"][0];
    EXPECT_EQ(pf["dataset"]["name"], "cao2008/pf_plain_normalized");
    EXPECT_EQ(pf["curves"].size(), 7u);
    EXPECT_GT(pf["summary"]["rms_N/mm"].get<double>(), 0.0);
    EXPECT_TRUE(pf["lab_spread"]["available"].get<bool>());
    const double f = pf["lab_spread"]["fraction_inside"].get<double>();
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    EXPECT_FALSE(j["comparisons"][1]["lab_spread"]["available"].get<bool>());
    const auto html = read(out + "/report.html");
    EXPECT_NE(html.find("<svg"), std::string::npos);
    EXPECT_NE(html.find("shear angle [deg]"), std::string::npos);
    EXPECT_NE(html.find("normalized shear force [N/mm]"), std::string::npos);
    EXPECT_NE(html.find("crosshead displacement [mm]"), std::string::npos);
    EXPECT_NE(html.find("No measurement to compare with"), std::string::npos);  // biaxial
    EXPECT_FALSE(fs::exists(out + "/report.html.partial"));
  }
}

TEST_F(CompareCommand, BadDataExitTwoWithTheReasonAndWriteNothing) {
  const std::string header = "legend_label,shear_angle_deg,value,unit\n";
  struct Case {
    std::string name, text, reason;
  };
  for (const Case& c : {Case{"nan.csv", header + "A,0,0\nA,10,nan\n", "finite number"},
                        Case{"unsorted.csv", header + "A,0,0\nA,20,0.1\nA,10,0.05\n", "sorted increasing"},
                        Case{"unit.csv", header + "A,0,0,N\nA,10,2,N\n", "'N/mm'"},
                        Case{"nooverlap.csv", header + "A,60,0.5,N/mm\nA,80,1.0,N/mm\n", "common range"}}) {
    std::string text = c.text;
    if (c.name == "nan.csv" || c.name == "unsorted.csv") {  // add the unit column
      std::string fixed, line;
      std::istringstream in(text);
      std::getline(in, line);
      fixed = line + "\n";
      while (std::getline(in, line)) fixed += line + ",N/mm\n";
      text = fixed;
    }
    const auto path = testing::write_temp(c.name, text);
    const std::string out = base + "/bad_" + c.name;
    const auto r = run(base + "/tables_csv --data " + path + " -o " + out);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos) << c.name << ": the file is named: " << r.err;
    EXPECT_FALSE(fs::exists(out + "/compare.json")) << c.name;
  }
  const auto missing = run(base + "/no_such_tables.h5 --data cao2008/pf_plain_normalized -o " + base + "/x");
  EXPECT_EQ(missing.code, 2) << missing.err;
  const auto unknown = run(base + "/tables.h5 --data cao2008/biaxial -o " + base + "/x");
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("cao2008/pf_plain_normalized"), std::string::npos) << unknown.err;
}

TEST_F(CompareCommand, ShippedPlainMesoTablesThroughTheMacroTestsInsideTheLabsSpread) {
  // The tables the meso predicts for the plain glass cell (identified on two angles of the
  // picture frames, Fig. 28) through the macro bias extension, against the normalized curves of
  // Fig. 39 that no fit used, and the macro picture frame against Fig. 28.
  const std::string out = base + "/out_meso_plain";
  const auto r = run(common::data_dir() + "/tables/meso_plain_glass --simulate -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = common::parse_json_file(out + "/compare.json");
  const double be = j["simulated_bias_extension_normalized"]["lab_spread"]["fraction_inside"];
  const double pf = j["simulated_picture_frame"]["lab_spread"]["fraction_inside"];
  std::printf("inside the labs' spread: bias extension (Fig. 39) %.3f, picture frame (Fig. 28) %.3f\n", be, pf);
  EXPECT_GT(be, 0.8);
  EXPECT_GT(pf, 0.9);
}

}  // namespace
}  // namespace wovenform::pipelines::compare
