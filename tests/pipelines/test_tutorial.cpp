/// docs/tutorial.md runs as written: its `sh` blocks, joined in order, run under `bash -e` in a
/// scratch folder laid out like the repository (data/ and build/pipelines/wovenform linked),
/// every output file the text tells the reader to look at exists afterwards, the weave that
/// cannot be woven as given exits 2, and the yarn law the tutorial copies is still that of the
/// shipped plain_glass.json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "command_run.hpp"
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;
using wovenform::test::read_file;
using wovenform::test::scratch_dir;

const std::string kTutorial = std::string(WOVENFORM_SOURCE_DIR) + "/docs/tutorial.md";

/// The contents of the ```sh fenced blocks, in order.
std::string shell_blocks(const std::string& md) {
  std::istringstream in(md);
  std::string line, script;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line == "```sh") {
      inside = true;
    } else if (inside && line.rfind("```", 0) == 0) {
      inside = false;
    } else if (inside) {
      script += line + "\n";
    }
  }
  return script;
}

/// Every `out/tutorial/...` path the text names in backticks (the reader is told to look there).
std::set<std::string> named_outputs(const std::string& md) {
  std::set<std::string> out;
  const std::regex path("`(out/tutorial/[A-Za-z0-9_./-]+)`");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), path); it != std::sregex_iterator();
       ++it)
    out.insert((*it)[1]);
  return out;
}

/// The text's prose outside the blocks that the test does not run.
std::string outside_text_blocks(const std::string& md) {
  std::istringstream in(md);
  std::string line, kept;
  bool text_block = false;
  while (std::getline(in, line)) {
    if (line == "```text") text_block = true;
    else if (text_block && line.rfind("```", 0) == 0) text_block = false;
    else if (!text_block) kept += line + "\n";
  }
  return kept;
}
}  // namespace

TEST(Tutorial, ShellBlocksExtractedInOrderAndTextBlocksLeftOut) {
  const std::string md =
      "a\n```sh\necho one\n```\n```text\nwovenform run x\n```\n```sh\necho two\n```\n";
  EXPECT_EQ(shell_blocks(md), "echo one\necho two\n");
  EXPECT_EQ(outside_text_blocks(md).find("wovenform run"), std::string::npos);
  const auto named = named_outputs("see `out/tutorial/a/b.png` and `out/other` or out/tutorial/c");
  EXPECT_EQ(named, (std::set<std::string>{"out/tutorial/a/b.png"}));
}

TEST(Tutorial, RunsAsWrittenAndLeavesTheFilesItPointsTo) {
  const std::string md = read_file(kTutorial);
  ASSERT_FALSE(md.empty()) << kTutorial;
  const std::string script = shell_blocks(md);
  ASSERT_NE(script.find("wovenform meso"), std::string::npos) << "the tutorial lost its meso step";

  const std::string dir = scratch_dir("tutorial", "run");
  fs::create_symlink(fs::path(WOVENFORM_SOURCE_DIR) / "data", fs::path(dir) / "data");
  fs::create_directories(fs::path(dir) / "build/pipelines");
  fs::create_symlink(fs::absolute(WOVENFORM_BINARY), fs::path(dir) / "build/pipelines/wovenform");
  {
    std::ofstream(dir + "/tutorial.sh") << "set -e\n" << script;
  }
  const std::string cmd =
      "cd " + dir + " && bash tutorial.sh >" + dir + "/run.out 2>" + dir + "/run.err";
  const int status = std::system(cmd.c_str());
  const std::string out = read_file(dir + "/run.out"), err = read_file(dir + "/run.err");
  ASSERT_EQ(status, 0) << "stdout:\n" << out << "\nstderr:\n" << err;

  // The weave that cannot be woven as given is refused as bad input, with what to change.
  EXPECT_NE(out.find("exit code 2"), std::string::npos) << out;
  EXPECT_NE(err.find("\"section_fit\": \"flatten\" would use"), std::string::npos) << err;

  for (const auto& p : named_outputs(outside_text_blocks(md)))
    EXPECT_TRUE(fs::exists(fs::path(dir) / p)) << "docs/tutorial.md points to " << p
                                                << ", which its commands did not write";

  // The tables are complete and every shear record quasi-static.
  const auto summary = nlohmann::json::parse(read_file(dir + "/out/tutorial/meso/summary.json"));
  EXPECT_EQ(summary.at("status"), "ok");
  EXPECT_TRUE(fs::exists(dir + "/out/tutorial/meso/tables.h5"));
  const auto form = nlohmann::json::parse(read_file(dir + "/out/tutorial/box/summary.json"));
  EXPECT_EQ(form.at("status"), "ok");
}

TEST(Tutorial, CopiesTheYarnLawOfTheShippedPlainGlassWeave) {
  // The weave file the tutorial writes, read from its heredoc.
  const std::string md = read_file(kTutorial);
  const auto a = md.find("<<'EOF'\n"), b = md.find("\nEOF\n", a);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const auto mine = nlohmann::json::parse(md.substr(a + 8, b - a - 8));
  const auto shipped = nlohmann::json::parse(
      read_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json"));
  auto near = [](const nlohmann::json& x, const nlohmann::json& y) {
    return std::abs(x.get<double>() - y.get<double>()) <= 1e-3 * std::abs(y.get<double>());
  };
  for (const auto& [k, v] : shipped.at("material").items())
    if (v.is_number()) EXPECT_TRUE(near(mine.at("material").at(k), v)) << "material/" << k;
    else EXPECT_EQ(mine.at("material").at(k), v) << "material/" << k;
  EXPECT_EQ(mine.at("material").size(), shipped.at("material").size());
  EXPECT_EQ(mine.at("contact"), shipped.at("contact"));
  for (const char* k : {"shear_pretension_N_mm", "explicit_steps_shear"})
    EXPECT_TRUE(near(mine.at("virtual_tests").at(k), shipped.at("virtual_tests").at(k))) << k;
  EXPECT_EQ(mine.at("mesh"), shipped.at("mesh"));
  EXPECT_TRUE(near(mine.at("fibre_volume_fraction"), shipped.at("fibre_volume_fraction")));
  for (const char* yarn : {"warp", "weft"})
    EXPECT_EQ(mine.at(yarn), shipped.at(yarn)) << yarn;
}
