// The fuzz test of the inputs (issue 19): the shipped scenes, weaves, pipelines and tables,
// mutated (keys deleted, renamed or added, values of every JSON type, huge and tiny numbers,
// deep nesting, truncated, garbage and hostile bytes, CSV cells, rows and headers), a fixed
// seed, run in-process through the loaders the commands use before any solve. Every case must
// end as the command would with exit 0 (accepted), 2 (InputError) or 3 (NumericalError), with a
// message that names the file; anything else (another exception: exit 1, a crash, a case that
// takes seconds) fails the test with the mutation that did it. docs/reliability.md has the
// counts. The inputs that once crashed `form` are kept as regression cases, through the binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "common/errors.hpp"
#include "input_mutations.hpp"
#include "macro/scenes/scene.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "pipelines/form_output.hpp"
#include "pipelines/meso_output.hpp"
#include "pipelines/run_pipeline.hpp"

#include "scratch_files.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t seed = 20261218;
/// A loader that takes this long on one input is a hang in the making (the slowest shipped
/// input loads in about 0.1 s).
constexpr double slow_case_s = 5.0;

std::string tmp_dir(const std::string& name) { return wovenform::test::scratch_dir("wovenform_fuzz", name); }
std::string read(const std::string& path) { return wovenform::test::read_file(path); }
void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}
std::string data(const std::string& rel) {
  return std::string(WOVENFORM_SOURCE_DIR) + "/data/" + rel;
}

/// The start of a mutated input, printable, for a failure message.
std::string shown(const std::string& text) {
  std::string s = json(text.substr(0, 300)).dump(-1, ' ', true, json::error_handler_t::replace);
  return s + (text.size() > 300 ? " (" + std::to_string(text.size()) + " bytes)" : "");
}

/// Outcomes of one kind of input, as exit codes.
struct Tally {
  int cases = 0;
  std::map<int, int> by_code;
  std::map<int, double> seconds_by_code;
  double slowest_s = 0;
  std::string slowest;
};

/// Runs `load` on `file`; any outcome but exit 0, 2 (naming `names`) or 3 is a test failure.
void check_case(const std::function<void()>& load, const std::string& names,
                const std::string& what, const std::string& text, Tally& tally) {
  const auto t0 = std::chrono::steady_clock::now();
  int code = 0;
  std::string msg;
  try {
    load();
  } catch (const wovenform::common::InputError& e) {
    code = 2;
    msg = e.what();
  } catch (const wovenform::common::NumericalError& e) {
    code = 3;
    msg = e.what();
  } catch (const std::exception& e) {
    code = 1;
    msg = e.what();
  } catch (...) {  // gmsh throws std::string
    code = 1;
    msg = "a non-standard exception";
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++tally.cases;
  ++tally.by_code[code];
  tally.seconds_by_code[code] += s;
  if (s > tally.slowest_s) tally.slowest_s = s, tally.slowest = what;
  const std::string what_short = what.substr(0, 300), msg_short = msg.substr(0, 600);
  EXPECT_NE(code, 1) << what_short << ": exit 1 (" << msg_short << ") on " << shown(text);
  if (code == 2 || code == 3) {
    EXPECT_NE(msg.find(names), std::string::npos)
        << what_short << ": the message does not name " << names << ": " << msg_short;
    // a short message: the place and a quote, never the rest of the file
    EXPECT_LT(msg.size(), 1500u) << what_short << ": " << msg.substr(0, 400) << "...";
  }
  EXPECT_LT(s, slow_case_s) << what_short << ": " << s << " s on " << shown(text);
}

void report(const std::string& kind, const Tally& t) {
  std::printf(
      "fuzz %-9s %5d cases: exit 0 %4d, exit 2 %4d, exit 3 %4d, other %d; slowest %.3f s (%s)\n",
      kind.c_str(), t.cases, t.by_code.count(0) ? t.by_code.at(0) : 0,
      t.by_code.count(2) ? t.by_code.at(2) : 0, t.by_code.count(3) ? t.by_code.at(3) : 0,
      t.by_code.count(1) ? t.by_code.at(1) : 0, t.slowest_s, t.slowest.c_str());
  for (const auto& [code, secs] : t.seconds_by_code)
    std::printf("  exit %d: %.1f s in all, %.1f ms a case\n", code, secs,
                1e3 * secs / t.by_code.at(code));
  EXPECT_EQ(t.by_code.count(1), 0u);
  // The mutations must reach both sides: accepted inputs and refused ones.
  EXPECT_GT(t.by_code.count(2) ? t.by_code.at(2) : 0, t.cases / 4) << kind;
  EXPECT_GT(t.by_code.count(0) ? t.by_code.at(0) : 0, 0) << kind;
}

/// `form` up to its first step.
void load_form(const std::string& path) {
  const wovenform::macro::Scene scene = wovenform::macro::load_scene(path);
  (void)wovenform::pipelines::form_solver(scene);
}
}  // namespace

TEST(InputFuzz, Scenes) {
  const std::string d = tmp_dir("scenes");
  wovenform::test::InputMutator m(seed);
  Tally t;
  for (const char* name : {"square_box", "hemisphere", "picture_frame", "bias_extension"}) {
    const json base = json::parse(read(data(std::string("scenes/") + name + ".json")));
    for (int i = 0; i < 150; ++i) {
      std::string what = std::string(name) + " #" + std::to_string(i) + ": ";
      const std::string text = wovenform::test::expand_deep_marks(m.mutate_json(base, what));
      const std::string path = d + "/" + name + "_" + std::to_string(i) + ".json";
      write(path, text);
      check_case([&] { load_form(path); }, path, what, text, t);
    }
  }
  report("scenes", t);
  fs::remove_all(d);
}

TEST(InputFuzz, Weaves) {
  // What `meso` checks before its first solve: the document, the geometry, the virtual tests'
  // settings, then the cell mesh (gmsh, with the file's own mesh density).
  const std::string d = tmp_dir("weaves");
  wovenform::test::InputMutator m(seed + 1);
  Tally t;
  int meshed = 0;
  for (const char* name : {"plain_glass", "twill22_carbon"}) {
    const json base = json::parse(read(data(std::string("weaves/") + name + ".json")));
    for (int i = 0; i < 1000; ++i) {
      std::string what = std::string(name) + " #" + std::to_string(i) + ": ";
      const std::string text = wovenform::test::expand_deep_marks(m.mutate_json(base, what));
      const std::string path = d + "/" + name + "_" + std::to_string(i) + ".json";
      write(path, text);
      wovenform::pipelines::MesoRunOptions o;
      check_case(
          [&] {
            const auto in = wovenform::pipelines::load_meso_inputs(path, o);
            ++meshed;
            (void)wovenform::meso::mesh_cell(in.weave, path);
          },
          path, what, text, t);
    }
  }
  std::printf("fuzz weaves: %d accepted inputs meshed\n", meshed);
  report("weaves", t);
  fs::remove_all(d);
}

TEST(InputFuzz, Pipelines) {
  // `run` checks the pipeline, its weave (with the overrides) and scene, and its datasets.
  const std::string d = tmp_dir("pipelines");
  wovenform::test::InputMutator m(seed + 2);
  Tally t;
  for (const char* name : {"plain_glass_picture_frame", "twill22_carbon_square_box"}) {
    json base = json::parse(read(data(std::string("pipelines/") + name + ".json")));
    // the mutated copies live elsewhere: their weave and scene by absolute paths
    for (const char* key : {"weave", "scene"})
      base[key] =
          (fs::path(data("pipelines")) / base[key].get<std::string>()).lexically_normal().string();
    base["virtual_tests"] = {{"max_strain", 0.01}, {"increments_biaxial", 4}};  // overrides too
    for (int i = 0; i < 400; ++i) {
      std::string what = std::string(name) + " #" + std::to_string(i) + ": ";
      const std::string text = wovenform::test::expand_deep_marks(m.mutate_json(base, what));
      const std::string path = d + "/" + name + "_" + std::to_string(i) + ".json";
      write(path, text);
      check_case([&] { (void)wovenform::pipelines::load_pipeline(path); }, path, what, text, t);
    }
  }
  report("pipelines", t);
  fs::remove_all(d);
}

TEST(InputFuzz, Tables) {
  // A CSV table set (tables.json, tension.csv, shear.csv) with one file mutated, read by a
  // scene as `form` reads it (through the tension potential, the scenes' default).
  const std::string d = tmp_dir("tables");
  wovenform::test::InputMutator m(seed + 3);
  Tally t;
  const std::string scene = d + "/scene.json";
  write(scene, R"({"kind": "picture_frame", "material": {"tables": "set"},
                  "process": {"frame_mm": 140}, "mesh": {"element_size_mm": 14}})");
  for (const char* set : {"cao2008_plain_glass", "meso_plain_glass"}) {
    const std::string src = data(std::string("tables/") + set);
    for (int i = 0; i < 300; ++i) {
      fs::remove_all(d + "/set");
      fs::create_directories(d + "/set");
      for (const char* f : {"tables.json", "tension.csv", "shear.csv"})
        fs::copy_file(src + "/" + f, d + "/set/" + f);
      const char* file = i % 3 == 0 ? "tables.json" : i % 3 == 1 ? "tension.csv" : "shear.csv";
      std::string what = std::string(set) + "/" + file + " #" + std::to_string(i) + ": ";
      const std::string original = read(src + "/" + file);
      const std::string text =
          i % 3 == 0
              ? wovenform::test::expand_deep_marks(m.mutate_json(json::parse(original), what))
              : m.mutate_csv(original, what);
      write(d + "/set/" + file, text);
      check_case([&] { load_form(scene); }, d + "/set", what, text, t);
    }
  }
  report("tables", t);
  fs::remove_all(d);
}

namespace {
/// Runs the binary; its exit code and what it wrote on stderr.
int run_binary(const std::string& args, std::string& err) {
  const std::string e = tmp_dir("bin") + "/stderr.txt";
  const int s =
      std::system((std::string(WOVENFORM_BINARY) + " --quiet " + args + " 2>" + e).c_str());
  err = read(e);
  return WIFEXITED(s) ? WEXITSTATUS(s) : 128 + (WIFSIGNALED(s) ? WTERMSIG(s) : 0);
}
}  // namespace

TEST(InputFuzzRegression, HundredThousandNestedBracketsAreBadInput) {
  // Killed `wovenform form` with a stack overflow (exit 139) before the nesting limit.
  const std::string d = tmp_dir("deep");
  json scene = json::parse(read(data("scenes/picture_frame.json")));
  scene["description"] = "@@DEEP100000@@";
  json weave = json::parse(read(data("weaves/plain_glass.json")));
  weave["description"] = "@@DEEP100000@@";
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string deep_objects = [] {
    std::string s;
    for (int i = 0; i < 100000; ++i) s += "{\"a\":";
    return s + "1" + std::string(100000, '}');
  }();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"form", deep},
      {"form", deep_objects},
      {"form", wovenform::test::expand_deep_marks(scene.dump(1))},
      {"meso", wovenform::test::expand_deep_marks(weave.dump(1))},
      {"run", deep}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = d + "/deep_" + std::to_string(i) + ".json";
    write(path, cases[i].second);
    std::string err;
    EXPECT_EQ(run_binary(cases[i].first + " " + path + " -o " + d + "/out", err), 2)
        << cases[i].first << " " << path << ": " << err;
    EXPECT_NE(err.find(path + ": line "), std::string::npos) << err;
    EXPECT_NE(err.find("nesting deeper than 64"), std::string::npos) << err;
    EXPECT_LT(err.size(), 400u) << err;
  }
  EXPECT_FALSE(fs::exists(d + "/out/summary.json"));
  fs::remove_all(d);
}

TEST(InputFuzzRegression, TruncatedWeaveQuotesThePlaceNotTheFile) {
  // Was refused with a message that echoed the whole truncated text.
  const std::string d = tmp_dir("truncated");
  const std::string text = read(data("weaves/plain_glass.json"));
  for (const std::size_t cut : {std::size_t{3000}, text.size() / 2, text.size() - 2}) {
    const std::string path = d + "/truncated_" + std::to_string(cut) + ".json";
    write(path, text.substr(0, cut));
    std::string err;
    EXPECT_EQ(run_binary("meso " + path + " -o " + d + "/out", err), 2) << err;
    EXPECT_NE(err.find(path + ": line "), std::string::npos) << err;
    EXPECT_NE(err.find(", column "), std::string::npos) << err;
    EXPECT_NE(err.find("<-- here"), std::string::npos) << err;  // the quote of the place
    EXPECT_LT(err.size(), 400u) << err;
    // the quote is of the text just before the cut, at most 40 characters of it
    const std::string tail = text.substr(cut - 12, 12);
    if (tail.find_first_of("\"\\\n") == std::string::npos) {
      EXPECT_NE(err.find(tail), std::string::npos) << tail << " in " << err;
    }
  }
  fs::remove_all(d);
}

TEST(InputFuzzRegression, HostileFilesAreBadInput) {
  // Not a regular JSON file: a directory, a device that never ends, a file past the size limit.
  const std::string d = tmp_dir("hostile");
  const std::string big = d + "/big.json";
  {
    std::ofstream out(big, std::ios::binary);
    out << "[";
    const std::string chunk(1 << 20, ' ');
    for (int i = 0; i < 17; ++i) out << chunk;
    out << "]";
  }
  for (const std::string& path : {d, std::string("/dev/zero"), big}) {
    std::string err;
    EXPECT_EQ(run_binary("form " + path + " -o " + d + "/out", err), 2) << path << ": " << err;
    EXPECT_NE(err.find(path + ": "), std::string::npos) << err;
  }
  fs::remove_all(d);
}
