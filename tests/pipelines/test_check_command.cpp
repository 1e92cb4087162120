/// `wovenform check FILE [--kind ...]`: every shipped scene, weave, pipeline and table set is
/// valid and comes back with its defaults filled in; each kind of bad input exits 2 naming the
/// file, with the message of the command that would run it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command_run.hpp"
#include "common/config.hpp"
#include "common/table_file.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using wovenform::test::CommandResult;
using wovenform::test::run_wovenform;
using wovenform::test::scratch_dir;

const std::string data = std::string(WOVENFORM_SOURCE_DIR) + "/data";

std::vector<std::string> files_in(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> table_dirs() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(data + "/tables"))
    if (fs::exists(e.path() / "tables.json")) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// `check ARGS`, its stdout parsed (null when it is not JSON).
struct Checked {
  CommandResult r;
  json doc;
};
Checked check(const std::string& args, const std::string& dir) {
  Checked c{run_wovenform("check " + args, dir), nullptr};
  c.doc = json::parse(c.r.out, nullptr, false);
  if (c.doc.is_discarded()) c.doc = nullptr;
  return c;
}

/// The file's own values are kept and at least one default is added: the pointers of the
/// output's leaves that the file does not have.
std::vector<std::string> defaults_added(const json& file, const json& out) {
  const json file_leaves = file.flatten(), out_leaves = out.flatten();
  for (const auto& [ptr, v] : file_leaves.items()) {
    if (!v.is_null()) {
      EXPECT_EQ(out.value(json::json_pointer(ptr), json()), v) << ptr;
    }
  }
  std::vector<std::string> added;
  for (const auto& [ptr, v] : out_leaves.items())
    if (!file.contains(json::json_pointer(ptr))) added.push_back(ptr);
  return added;
}

void expect_shipped_json_valid(const std::string& kind, const std::vector<std::string>& files,
                               bool again) {
  ASSERT_FALSE(files.empty()) << kind;
  const std::string d = scratch_dir("wovenform_check", kind);
  for (const auto& f : files) {
    const Checked c = check(f, d);
    ASSERT_EQ(c.r.code, 0) << f << ": " << c.r.err;
    EXPECT_NE(c.r.err.find("a valid " + kind), std::string::npos) << f << ": " << c.r.err;
    ASSERT_TRUE(c.doc.is_object()) << f << ":\n" << c.r.out;
    const auto added = defaults_added(wovenform::common::parse_json_file(f), c.doc);
    EXPECT_FALSE(added.empty()) << f;
    if (!again) continue;
    // the effective input is itself a valid input of the kind, and its own effective input
    const std::string copy = d + "/effective_" + fs::path(f).filename().string();
    std::ofstream(copy) << c.r.out;
    const Checked c2 = check(copy + " --kind " + kind, d);
    EXPECT_EQ(c2.r.code, 0) << copy << ": " << c2.r.err;
    EXPECT_EQ(c2.doc, c.doc) << copy;
  }
}

/// What `check` says about a bad file: exit 2, the file's name and `expect` in the message.
void expect_bad(const std::string& args, const std::string& file, const std::string& expect,
                const std::string& dir) {
  const Checked c = check(args, dir);
  EXPECT_EQ(c.r.code, 2) << args << ": " << c.r.err;
  EXPECT_NE(c.r.err.find("wovenform: bad input: "), std::string::npos) << args << ": " << c.r.err;
  EXPECT_NE(c.r.err.find(file), std::string::npos) << args << ": " << c.r.err;
  EXPECT_NE(c.r.err.find(expect), std::string::npos) << args << ": " << c.r.err;
  EXPECT_EQ(c.r.out, "") << args;
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

/// A copy of a shipped table set whose tables.json is edited.
std::string tables_copy(const std::string& dir, const std::string& name,
                        const std::function<void(json&)>& edit) {
  const std::string t = dir + "/" + name;
  fs::create_directories(t);
  const std::string src = data + "/tables/cao2008_plain_glass";
  for (const char* f : {"tension.csv", "shear.csv"}) fs::copy_file(src + "/" + f, t + "/" + f);
  json meta = wovenform::common::parse_json_file(src + "/tables.json");
  edit(meta);
  write(t + "/tables.json", meta.dump(1));
  return t;
}

}  // namespace

TEST(CheckCommand, ShippedWeavesComeBackWithTheirDefaults) {
  expect_shipped_json_valid("weave", files_in(data + "/weaves", ".json"), true);
}

TEST(CheckCommand, ShippedScenesComeBackWithTheirDefaults) {
  expect_shipped_json_valid("scene", files_in(data + "/scenes", ".json"), true);
}

TEST(CheckCommand, ShippedPipelinesComeBackWithTheirDefaults) {
  // not checked again from a copy: their weave and scene paths are relative to the file
  expect_shipped_json_valid("pipeline", files_in(data + "/pipelines", ".json"), false);
}

TEST(CheckCommand, ShippedTableSetsAsDirectoryTablesJsonAndH5) {
  const auto dirs = table_dirs();
  ASSERT_FALSE(dirs.empty());
  const std::string d = scratch_dir("wovenform_check", "tables");
  for (const auto& t : dirs) {
    const Checked c = check(t, d);
    ASSERT_EQ(c.r.code, 0) << t << ": " << c.r.err;
    EXPECT_NE(c.r.err.find("a valid table set"), std::string::npos) << c.r.err;
    ASSERT_TRUE(c.doc.is_object()) << c.r.out;
    const json meta = wovenform::common::parse_json_file(t + "/tables.json");
    EXPECT_EQ(c.doc["warp_spacing_mm"], meta["warp_spacing_mm"]) << t;
    EXPECT_EQ(c.doc["provenance"], meta["provenance"]) << t;
    EXPECT_GE(c.doc["grids"]["gamma_rad"]["points"].get<int>(), 2) << t;
    EXPECT_GE(c.doc["grids"]["strain_warp"]["points"].get<int>(), 2) << t;
    // its tables.json names the same set; the same tables in HDF5 read the same
    EXPECT_EQ(check(t + "/tables.json", d).doc, c.doc) << t;
    const std::string h5 = d + "/" + fs::path(t).filename().string() + ".h5";
    wovenform::common::write_tables_h5(h5, wovenform::common::read_tables_csv(t));
    const Checked c5 = check(h5, d);
    ASSERT_EQ(c5.r.code, 0) << h5 << ": " << c5.r.err;
    EXPECT_EQ(c5.doc, c.doc) << h5;
  }
}

TEST(CheckCommand, TableSetDefaultsAreFilledIn) {
  const std::string d = scratch_dir("wovenform_check", "table_defaults");
  const std::string t = tables_copy(d, "bare", [](json& m) {
    for (const char* k : {"tension", "shear", "provenance"}) m.erase(k);
  });
  const Checked c = check(t, d);
  ASSERT_EQ(c.r.code, 0) << c.r.err;
  EXPECT_EQ(c.doc["tension"], (json{{"below", "clamp"}, {"above", "linear"}}));
  EXPECT_EQ(c.doc["shear"], (json{{"below", "clamp"}, {"above", "linear"}}));
  EXPECT_EQ(c.doc["provenance"], json::object());
}

TEST(CheckCommand, EachKindOfBadInputExitsTwoNamingTheFile) {
  const std::string d = scratch_dir("wovenform_check", "bad");
  const std::string malformed = write(d + "/malformed.json", R"({"kind": "square_box",)");
  expect_bad(malformed, "malformed.json", "line", d);
  const std::string scene =
      write(d + "/scene_stroke.json", R"({"kind": "square_box", "process": {"stroke_mm": -5}})");
  expect_bad(scene, "scene_stroke.json", "/process/stroke_mm", d);
  json weave = wovenform::common::parse_json_file(data + "/weaves/plain_glass.json");
  weave["warp"]["spacing_mm"] = -1;
  const std::string w = write(d + "/weave_spacing.json", weave.dump(1));
  expect_bad(w, "weave_spacing.json", "/warp/spacing_mm", d);
  const std::string p = write(d + "/pipeline_density.json",
                              R"({"weave": "w.json", "scene": "s.json", "density": "huge"})");
  expect_bad(p, "pipeline_density.json", "/density", d);
  const std::string t =
      tables_copy(d, "tables_spacing", [](json& m) { m["warp_spacing_mm"] = -1; });
  expect_bad(t, "tables_spacing", "/warp_spacing_mm", d);
  // a JSON file that is none of the kinds, and one forced to a kind it is not
  const std::string none = write(d + "/colour.json", R"({"colour": "blue"})");
  expect_bad(none, "colour.json", "--kind", d);
  const std::string array = write(d + "/array.json", "[1, 2]");
  expect_bad(array, "array.json", "--kind", d);
  expect_bad(data + "/scenes/square_box.json --kind weave", "square_box.json", "/", d);
  expect_bad(none + " --kind tables", "colour.json", "a table set", d);
  const Checked unknown_kind = check(none + " --kind cube", d);
  EXPECT_EQ(unknown_kind.r.code, 2);
  EXPECT_NE(unknown_kind.r.err.find("--kind"), std::string::npos) << unknown_kind.r.err;
  // missing files and directories
  expect_bad(d + "/no_such_scene.json", "no_such_scene.json", "cannot open", d);
  expect_bad(d + "/no_such_tables.h5", "no_such_tables.h5", "no such file", d);
  expect_bad(d + "/no_such_dir --kind tables", "no_such_dir", "no such file", d);
}

TEST(CheckCommand, SaysWhatTheCommandThatRunsTheFileWouldSay) {
  const std::string d = scratch_dir("wovenform_check", "same");
  // a scene valid for the schema that the scene builder refuses
  const std::string scene =
      write(d + "/die.json", R"({"kind": "square_box", "process": {"die_opening_width_mm": 60}})");
  json weave = wovenform::common::parse_json_file(data + "/weaves/plain_glass.json");
  weave["warp"]["width_mm"] = 2 * weave["warp"]["spacing_mm"].get<double>();  // overlapping yarns
  const std::string w = write(d + "/wide.json", weave.dump(1));
  const std::string p =
      write(d + "/missing_weave.json", R"({"weave": "no_such_weave.json", "scene": "s.json"})");
  fs::create_directories(d + "/bad_tables");
  const std::string t = tables_copy(d, "bad_tables/set", [](json&) {});
  write(t + "/shear.csv", "gamma_rad,shear_angle_deg,C_Nmm\n0,0,0\n0.1,5.7,1\n0.3,17,2\n");
  const std::string out = " -o " + d + "/out";
  const std::vector<std::pair<std::string, std::string>> same{
      {scene, "form " + scene + out},
      {w, "meso " + w + out},
      {p, "run " + p + out},
      {t, "compare " + t + " --data cao2008/pf_plain_normalized" + out}};
  for (const auto& [file, runs] : same) {
    const Checked c = check(file, d);
    const CommandResult r = run_wovenform("--quiet " + runs, d);
    EXPECT_EQ(c.r.code, 2) << file << ": " << c.r.err;
    EXPECT_EQ(r.code, 2) << runs << ": " << r.err;
    EXPECT_NE(c.r.err.find(fs::path(file).filename().string()), std::string::npos) << c.r.err;
    EXPECT_EQ(c.r.err, r.err) << runs;
  }
  EXPECT_FALSE(fs::exists(d + "/out"));
}
