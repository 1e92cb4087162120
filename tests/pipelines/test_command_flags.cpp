/// The same names for the same meaning on every subcommand: `-o DIR` / `--output DIR` (and the
/// hidden older `--out DIR`), and the global `--threads N` / `--quiet` also after the subcommand.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "command_run.hpp"
#include "common/config.hpp"

namespace {
namespace fs = std::filesystem;
using wovenform::test::run_wovenform;
using wovenform::test::scratch_dir;

const std::string source = WOVENFORM_SOURCE_DIR;

/// Every subcommand with what it needs besides its output directory, its input missing: the
/// command line parses, then the input is the first thing read (exit 2 naming it).
struct Sub {
  std::string name, args;
};
std::vector<Sub> subcommands(const std::string& missing) {
  const std::string data = " --data cao2008/pf_plain_normalized";
  return {{"form", missing},
          {"drape", missing},
          {"mesh", missing},
          {"meso", missing},
          {"compare", missing + data},
          {"run", missing},
          {"identify", missing + data + " --fit friction"}};
}

/// A picture frame of 2209 cells (the solver runs on threads from 2000) for 2 ms of process
/// time: under a second.
const char* small_frame = R"({"kind": "picture_frame",
  "material": {"tension": {"linear_N_per_yarn": 1000}, "shear": {"polynomial_Nmm_per_cell": [0.6, 0, 1.0]},
               "warp_spacing_mm": 5, "weft_spacing_mm": 5},
  "mesh": {"element_size_mm": 3}, "process": {"frame_mm": 140},
  "solver": {"duration_s": 0.002, "output_steps": 1}, "output": {"xdmf": false, "png": false}})";

}  // namespace

TEST(CommandFlags, EverySubcommandTakesItsOutputDirectoryAsOOrOutput) {
  const std::string d = scratch_dir("wovenform_flags", "output");
  const std::string missing = d + "/no_such_input.json";
  for (const auto& s : subcommands(missing))
    for (const char* flag : {"-o", "--output", "--out"}) {
      const auto r =
          run_wovenform("--quiet " + s.name + " " + s.args + " " + flag + " " + d + "/out", d);
      const std::string what = s.name + " " + flag;
      EXPECT_EQ(r.code, 2) << what << ": " << r.err;
      // past the command line (CLI11 would say "not expected"): the input's own error
      EXPECT_NE(r.err.find("wovenform: bad input:"), std::string::npos) << what << ": " << r.err;
      EXPECT_NE(r.err.find("no_such_input"), std::string::npos) << what << ": " << r.err;
      EXPECT_FALSE(fs::exists(d + "/out")) << what;
    }
}

TEST(CommandFlags, HelpNamesOutputAndHidesTheOldName) {
  const std::string d = scratch_dir("wovenform_flags", "help");
  for (const auto& s : subcommands("x")) {
    const auto r = run_wovenform(s.name + " --help", d);
    EXPECT_EQ(r.code, 0) << s.name << ": " << r.err;
    EXPECT_NE(r.out.find("-o,--output"), std::string::npos) << s.name << ":\n" << r.out;
    EXPECT_EQ(r.out.find("--out "), std::string::npos) << s.name << ":\n" << r.out;
  }
}

TEST(CommandFlags, OutputAndItsOldNameWriteWhereTheyAreTold) {
  const std::string d = scratch_dir("wovenform_flags", "mesh");
  const std::string weave = source + "/data/weaves/plain_glass.json";
  for (const char* flag : {"-o", "--output", "--out"}) {
    const std::string out = d + "/out" + flag;
    const auto r =
        run_wovenform("--quiet mesh " + weave + " --density coarse " + flag + " " + out, d);
    ASSERT_EQ(r.code, 0) << flag << ": " << r.err;
    EXPECT_TRUE(fs::exists(out + "/cell.json")) << flag;
  }
  const auto both = run_wovenform("--quiet mesh " + weave + " -o " + d + "/a --out " + d + "/b", d);
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
}

TEST(CommandFlags, QuietAndThreadsAlsoAfterTheSubcommand) {
  const std::string d = scratch_dir("wovenform_flags", "global");
  const std::string scene = source + "/data/scenes/picture_frame.json";
  const auto loud = run_wovenform("check " + scene, d);
  ASSERT_EQ(loud.code, 0) << loud.err;
  EXPECT_NE(loud.err.find("check: "), std::string::npos) << loud.err;
  for (const std::string& args :
       {"--quiet check " + scene, "check --quiet " + scene, "check " + scene + " --quiet"}) {
    const auto r = run_wovenform(args, d);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    EXPECT_EQ(r.err, "") << args;
    EXPECT_EQ(r.out, loud.out) << args;
  }
  // --threads reaches the solver from either side (summary.json records the threads it ran on)
  const std::string frame = d + "/frame.json";
  std::ofstream(frame) << small_frame;
  for (const std::string& args : {"--threads 3 --quiet form " + frame + " -o " + d + "/before",
                                  "form " + frame + " --threads 3 --quiet -o " + d + "/after"}) {
    const auto r = run_wovenform(args, d);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    const std::string out = d + (args[0] == '-' ? "/before" : "/after");
    EXPECT_EQ(wovenform::common::parse_json_file(out + "/summary.json")["threads"], 3) << args;
  }
  // and its check too: a negative count is refused wherever it is written
  const auto bad = run_wovenform("meso --threads=-1 " + d + "/no_such_weave.json", d);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--threads"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find("not expected"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find("no_such_weave"), std::string::npos) << bad.err;
  const auto ok = run_wovenform("meso --threads 1 " + d + "/no_such_weave.json", d);
  EXPECT_EQ(ok.code, 2);
  EXPECT_NE(ok.err.find("wovenform: bad input:"), std::string::npos) << ok.err;
  EXPECT_NE(ok.err.find("no_such_weave"), std::string::npos) << ok.err;
}
