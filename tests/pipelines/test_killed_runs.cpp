// Runs killed with SIGKILL (issue 19): `form` and `meso` leave nothing that looks finished
// (summary.json is the mark of a finished run and is written last; the previous run's is removed
// first), a `meso` rerun reuses the load cases finished before the kill and gives tables equal,
// bit for bit, to an uninterrupted run's; a changed input recomputes exactly the cases it
// affects; a second run into a directory in use exits 2 and a killed run leaves no stale lock.
// The coarse plain cell with short ramps: each meso run takes 10-20 s on this machine.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/table_file.hpp"
#include "meso/virtual_tests/load_case_record.hpp"

#include "scratch_files.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string tmp_dir(const std::string& name) { return wovenform::test::scratch_dir("wovenform_test_killed", name); }
std::string read(const std::string& path) { return wovenform::test::read_file(path); }

/// The binary started with `args`, its stdout and stderr into `log`.
pid_t start(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(WOVENFORM_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(WOVENFORM_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}
/// Exit code, or 128 + the signal that ended it.
int wait_for_exit(pid_t pid) {
  int s = 0;
  ::waitpid(pid, &s, 0);
  return WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
}
int run(const std::vector<std::string>& args, const std::string& log) {
  return wait_for_exit(start(args, log));
}
/// Waits until `cond` holds (true) or `timeout_s` passes (false).
bool wait_until(const std::function<bool()>& cond, double timeout_s) {
  const auto t0 = Clock::now();
  while (!cond()) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The shipped plain cell with short ramps (the shear in "flag" mode: it goes on when a record is
/// not quasi-static, so the short ramp still gives a table), written to dir/weave.json.
std::string small_weave(const std::string& dir, const std::function<void(json&)>& edit = {}) {
  json w = json::parse(read(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json"));
  // Ramps this short jolt the crossovers: the one-point hexahedra ride them (what is tested is
  // the kill and the rerun, on the cheaper element).
  w["element"] = {{"integration", "uniform_strain"}, {"hourglass_ratio", 1e-4}};
  w["virtual_tests"]["max_strain"] = 0.015;
  w["virtual_tests"].update({{"k_values", {0, 1, "inf"}},
                             {"explicit_steps_biaxial", 300},
                             {"increments_biaxial", 3},
                             {"explicit_steps_shear", 600},
                             {"increments_shear", 3},
                             {"shear_max_deg", 5},
                             {"explicit_shear_when_dynamic", "flag"}});
  if (edit) edit(w);
  const std::string p = dir + "/weave.json";
  std::ofstream(p) << w.dump(1);
  return p;
}
std::vector<std::string> meso_args(const std::string& weave, const std::string& out) {
  return {"--threads", "2", "meso", weave, "--density", "coarse", "-o", out};
}
/// Finished load cases kept in a meso output directory.
int kept_cases(const std::string& out) {
  int n = 0;
  if (fs::exists(out + "/cases"))
    for (const auto& f : fs::directory_iterator(out + "/cases"))
      n += f.path().extension() == ".json" &&
           f.path().string().find(".partial") == std::string::npos;
  return n;
}
/// The "reused" flag of every load case of a summary.
std::map<std::string, bool> reused_flags(const std::string& out) {
  std::map<std::string, bool> r;
  const json s = json::parse(read(out + "/summary.json"));
  for (const auto& c : s["load_cases"]) r[c["name"].get<std::string>()] = c["reused"].get<bool>();
  return r;
}

/// Two table sets equal bit for bit: grids, values, spacings.
void expect_same_tables(const std::string& a_path, const std::string& b_path) {
  const auto a = wovenform::common::read_tables_h5(a_path),
             b = wovenform::common::read_tables_h5(b_path);
  auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(a.t11_N.values(), b.t11_N.values())) << "T11";
  EXPECT_TRUE(same(a.t22_N.values(), b.t22_N.values())) << "T22";
  EXPECT_TRUE(same(a.c_Nmm.values(), b.c_Nmm.values())) << "C";
  EXPECT_TRUE(same({a.t11_N.x0(), a.t11_N.dx(), a.t11_N.y0(), a.t11_N.dy(), a.c_Nmm.x0(),
                    a.c_Nmm.dx(), a.warp_spacing_mm, a.weft_spacing_mm},
                   {b.t11_N.x0(), b.t11_N.dx(), b.t11_N.y0(), b.t11_N.dy(), b.c_Nmm.x0(),
                    b.c_Nmm.dx(), b.warp_spacing_mm, b.weft_spacing_mm}))
      << "grids";
}

/// Nothing in `out` that looks like a finished run.
void expect_nothing_finished(const std::string& out, const std::vector<std::string>& finals) {
  for (const auto& f : finals) EXPECT_FALSE(fs::exists(out + "/" + f)) << out << "/" << f;
}
}  // namespace

TEST(KilledRuns, MesoKilledAfterACaseResumesWithTheTablesOfAnUninterruptedRun) {
  const std::string d = tmp_dir("meso_resume");
  const std::string weave = small_weave(d);
  auto t0 = Clock::now();
  ASSERT_EQ(run(meso_args(weave, d + "/whole"), d + "/whole.log"), 0) << read(d + "/whole.log");
  const double whole_s = seconds_since(t0);

  // Killed as soon as its first case is kept: the two others are still running.
  const pid_t pid = start(meso_args(weave, d + "/killed"), d + "/killed.log");
  ASSERT_TRUE(wait_until([&] { return kept_cases(d + "/killed") >= 1; }, 120))
      << read(d + "/killed.log");
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_for_exit(pid), 128 + SIGKILL);
  const int kept = kept_cases(d + "/killed");
  EXPECT_LT(kept, 3);  // killed before the end
  expect_nothing_finished(d + "/killed",
                          {"summary.json", "tables.h5", "tables_partial.h5", "tables_csv"});

  // The rerun into the same directory: no stale lock, the kept cases reused.
  t0 = Clock::now();
  ASSERT_EQ(run(meso_args(weave, d + "/killed"), d + "/rerun.log"), 0) << read(d + "/rerun.log");
  const double rerun_s = seconds_since(t0);
  const std::string log = read(d + "/rerun.log");
  EXPECT_NE(log.find("reused: finished by an earlier run with the same inputs"), std::string::npos)
      << log;
  const json s = json::parse(read(d + "/killed/summary.json"));
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["cases_reused"].get<int>(), kept);
  const auto flags = reused_flags(d + "/killed");
  EXPECT_TRUE(flags.at("biaxial_k0"));    // the first ray kept (the shear runs longest)
  EXPECT_TRUE(flags.at("biaxial_kinf"));  // its mirror, reused with it
  EXPECT_FALSE(flags.at("shear"));
  expect_same_tables(d + "/whole/tables.h5", d + "/killed/tables.h5");
  // and every curve of every case, as kept
  for (const char* c : {"biaxial_k0", "biaxial_k1", "shear"}) {
    const json a = json::parse(read(d + "/whole/cases/" + c + ".json"))["result"];
    const json b = json::parse(read(d + "/killed/cases/" + c + ".json"))["result"];
    for (const char* curve :
         {"eps11", "eps22", "t11_N", "t22_N", "gamma_rad", "couple_Nmm", "net_work_mJ"})
      EXPECT_EQ(a[curve], b[curve]) << c << " " << curve;
  }
  std::printf(
      "meso coarse set: %.1f s uninterrupted, %d of 3 computed cases kept at the kill, "
      "rerun %.1f s\n",
      whole_s, kept, rerun_s);
  fs::remove_all(d);
}

TEST(KilledRuns, MesoRerunRecomputesExactlyTheCasesAChangedInputAffects) {
  const std::string d = tmp_dir("meso_changed");
  ASSERT_EQ(run(meso_args(small_weave(d), d + "/out"), d + "/first.log"), 0)
      << read(d + "/first.log");
  const auto first = wovenform::common::read_tables_h5(d + "/out/tables.h5");
  // The tables' grid only: every case reused, the tables assembled again on 7 points.
  auto t0 = Clock::now();
  ASSERT_EQ(run(meso_args(small_weave(d, [](json& w) { w["virtual_tests"]["grid_points"] = 7; }),
                          d + "/out"),
                d + "/grid.log"),
            0)
      << read(d + "/grid.log");
  const double all_reused_s = seconds_since(t0);
  for (const auto& [name, reused] : reused_flags(d + "/out")) EXPECT_TRUE(reused) << name;
  EXPECT_EQ(wovenform::common::read_tables_h5(d + "/out/tables.h5").t11_N.nx(), 7);
  // A shear setting: the rays reused, the shear computed again.
  ASSERT_EQ(run(meso_args(small_weave(d, [](json& w) { w["virtual_tests"]["shear_max_deg"] = 4; }),
                          d + "/out"),
                d + "/shear.log"),
            0)
      << read(d + "/shear.log");
  const auto flags = reused_flags(d + "/out");
  EXPECT_TRUE(flags.at("biaxial_k0"));
  EXPECT_TRUE(flags.at("biaxial_k1"));
  EXPECT_TRUE(flags.at("biaxial_kinf"));
  EXPECT_FALSE(flags.at("shear"));
  const std::string log = read(d + "/shear.log");
  EXPECT_NE(
      log.find(
          "shear          computed again: its inputs changed (weave/virtual_tests/shear_max_deg)"),
      std::string::npos)
      << log;
  const auto second = wovenform::common::read_tables_h5(d + "/out/tables.h5");
  EXPECT_EQ(second.t11_N.values(), first.t11_N.values());    // the same rays
  EXPECT_NEAR(second.c_Nmm.x_last(), 4 * M_PI / 180, 1e-9);  // the new shear
  EXPECT_LT(all_reused_s, 8.0);  // no case computed: the mesh and the tables only
  fs::remove_all(d);
}

TEST(KilledRuns, ASecondMesoIntoADirectoryInUseExitsTwo) {
  const std::string d = tmp_dir("meso_lock");
  const std::string weave = small_weave(d);
  const pid_t first = start(meso_args(weave, d + "/out"), d + "/first.log");
  // the first run holds the lock once it has written who it is
  ASSERT_TRUE(wait_until([&] { return read(d + "/out/.wovenform.lock").find("pid ") == 0; }, 60))
      << read(d + "/first.log");
  const int second = run(meso_args(weave, d + "/out"), d + "/second.log");
  const std::string err = read(d + "/second.log");
  ::kill(first, SIGKILL);
  wait_for_exit(first);
  EXPECT_EQ(second, 2) << err;
  EXPECT_NE(err.find(d + "/out: the output directory is in use by another wovenform run (pid " +
                     std::to_string(first)),
            std::string::npos)
      << err;
  // killed, it leaves no lock behind: the next run into the directory gets it
  const pid_t third = start(meso_args(weave, d + "/out"), d + "/third.log");
  EXPECT_TRUE(wait_until(
      [&] { return read(d + "/out/.wovenform.lock").find("pid " + std::to_string(third)) == 0; },
      60))
      << read(d + "/third.log");
  ::kill(third, SIGKILL);
  wait_for_exit(third);
  fs::remove_all(d);
}

TEST(KilledRuns, FormKilledMidRunLeavesNothingThatLooksFinished) {
  const std::string d = tmp_dir("form");
  json scene =
      json::parse(read(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/square_box.json"));
  scene["mesh"]["element_size_mm"] = 5;
  const std::string full = d + "/square_box.json";
  std::ofstream(full) << scene.dump(1);
  json shortened = scene;
  shortened["solver"]["duration_s"] = 0.002;  // a finished run in the directory first
  const std::string brief = d + "/brief.json";
  std::ofstream(brief) << shortened.dump(1);
  const std::string out = d + "/out";
  ASSERT_EQ(run({"--threads", "1", "form", brief, "-o", out}, d + "/brief.log"), 0)
      << read(d + "/brief.log");
  ASSERT_TRUE(fs::exists(out + "/summary.json"));

  const pid_t pid = start({"--threads", "1", "form", full, "-o", out}, d + "/full.log");
  // mid-run: its time series has started
  ASSERT_TRUE(wait_until([&] { return fs::exists(out + "/result.h5.partial"); }, 60))
      << read(d + "/full.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_for_exit(pid), 128 + SIGKILL) << read(d + "/full.log");
  // the previous run's files are gone and none of this one's is final
  expect_nothing_finished(out, {"summary.json", "history.csv", "elements.csv", "result.xdmf",
                                "result.h5", "shear_angle.png"});
  EXPECT_TRUE(fs::exists(out + "/result.h5.partial"));  // what there is says it is partial
  // and the directory is free again
  EXPECT_EQ(run({"--threads", "1", "form", brief, "-o", out}, d + "/again.log"), 0)
      << read(d + "/again.log");
  EXPECT_EQ(json::parse(read(out + "/summary.json"))["status"], "ok");
  fs::remove_all(d);
}
