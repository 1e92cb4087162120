// `mpirun -n 2 wovenform meso`: the load cases spread over two ranks give the results of one
// process bit for bit (records and CSVs of every case), a failed case is reported as one process
// reports it, and a rank killed during the run ends it instead of leaving rank 0 waiting.
// `mpirun -n 2 wovenform identify`: the evaluations of one process, each Jacobian's shared.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "scratch_files.hpp"

#ifdef WOVENFORM_MPIEXEC
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string tmp_dir(const std::string& name) {
  return wovenform::test::scratch_dir("wovenform_test_mpi", name);
}
std::string text_of(const fs::path& p) { return wovenform::test::read_file(p.string()); }

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

/// The coarse plain cell with a short set: rays k = 0, 1 (and inf, mirrored) to 0.5 % and the
/// shear to 6 deg, one-point hexahedra (what is tested is the ranks, not the element: the
/// cheaper element keeps the test short). With 1 500 ramp steps the uniaxial ray does not relax
/// in time and fails (exit 3); the equibiaxial ray and the shear finish.
std::string short_weave(const std::string& dir) {
  json w = json::parse(text_of(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json"));
  w.erase("identification");
  w["element"] = {{"integration", "uniform_strain"}, {"hourglass_ratio", 1e-4}};
  json& vt = w["virtual_tests"];
  vt["k_values"] = json::array({0, 1, "inf"});
  vt["max_strain"] = 0.005;
  vt["explicit_steps_biaxial"] = 1500;
  vt["shear_max_deg"] = 6;
  vt["increments_shear"] = 3;
  vt["explicit_steps_shear"] = 1500;
  const std::string path = dir + "/short.json";
  std::ofstream(path) << w.dump(1);
  return path;
}

/// The environment that lets Open MPI run as root (CI), and copy between ranks without the
/// cross-memory attach that containers often forbid (ptrace rules).
const char* mpi_env =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "OMPI_MCA_btl_vader_single_copy_mechanism=none ";

/// A case record without its timings (the keys ending in _s).
json without_timings(json j) {
  if (j.is_object()) {
    json o = json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k.size() > 2 && k.compare(k.size() - 2, 2, "_s") == 0) continue;
      o[k] = without_timings(it.value());
    }
    return o;
  }
  if (j.is_array()) {
    json a = json::array();
    for (const auto& v : j) a.push_back(without_timings(v));
    return a;
  }
  return j;
}
}  // namespace

TEST(MpiRanks, TwoRanksGiveTheResultsOfOneProcessBitForBit) {
  const std::string dir = tmp_dir("equal");
  const std::string weave = short_weave(dir);
  const std::string args =
      std::string(" --quiet --threads 1 meso ") + weave + " --density coarse -o ";
  const int one = exit_code(std::system((std::string(WOVENFORM_BINARY) + args + dir + "/one 2>" +
                                         dir + "/one.err").c_str()));
  const int two = exit_code(std::system((std::string(mpi_env) + WOVENFORM_MPIEXEC +
                                         " -n 2 --oversubscribe " + WOVENFORM_BINARY + args +
                                         dir + "/two >" + dir + "/two.out 2>" + dir + "/two.err")
                                            .c_str()));
  // The uniaxial ray fails in both, with the same diagnosis; the run exits 3 in both.
  EXPECT_EQ(one, 3) << text_of(dir + "/one.err");
  EXPECT_EQ(two, 3) << text_of(dir + "/two.err");
  const json s1 = json::parse(text_of(dir + "/one/summary.json"));
  const json s2 = json::parse(text_of(dir + "/two/summary.json"));
  EXPECT_EQ(s1.at("mpi_ranks"), 1);
  EXPECT_EQ(s2.at("mpi_ranks"), 2);
  EXPECT_EQ(s1.at("status"), s2.at("status"));
  ASSERT_EQ(s1.at("load_cases").size(), s2.at("load_cases").size());
  int failed = 0;
  for (std::size_t i = 0; i < s1["load_cases"].size(); ++i) {
    const json& a = s1["load_cases"][i];
    const json& b = s2["load_cases"][i];
    EXPECT_EQ(a.at("name"), b.at("name"));
    EXPECT_EQ(a.at("status"), b.at("status")) << a.at("name");
    EXPECT_EQ(a.value("diagnosis", ""), b.value("diagnosis", "")) << a.at("name");
    failed += a.at("status") != "ok";
  }
  EXPECT_EQ(failed, 2);  // k = 0 and its mirror inf
  // Every case's CSV byte for byte, and the finished cases' exact records but for the timings.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir + "/one/cases")) {
    const fs::path other = fs::path(dir) / "two" / "cases" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    if (e.path().extension() == ".csv") {
      EXPECT_EQ(text_of(e.path()), text_of(other)) << e.path().filename();
    } else {
      EXPECT_EQ(without_timings(json::parse(text_of(e.path()))),
                without_timings(json::parse(text_of(other))))
          << e.path().filename();
    }
    ++files;
  }
  EXPECT_GE(files, 5);  // 4 CSVs and the records of the two finished cases
  // Rank 0 alone wrote the outputs and the progress.
  EXPECT_EQ(text_of(dir + "/two.out").find("rank 1"), std::string::npos);
}

TEST(MpiRanks, IdentifyOnTwoRanksMakesTheEvaluationsOfOneProcess) {
  // Two parameters: each Jacobian's two differences are computed at once, one on each rank.
  const std::string dir = tmp_dir("identify");
  // The shipped cell on the one-point hexahedra: a ramp of 800 steps to 5 deg jolts the
  // crossovers, which the 2x2x2 points (the default) do not ride; what is tested is the ranks.
  json w = json::parse(text_of(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json"));
  w["element"] = {{"integration", "uniform_strain"}, {"hourglass_ratio", 1e-4}};
  std::ofstream(dir + "/weave.json") << w.dump(1);
  const std::string args =
      std::string(" --quiet --threads 1 identify ") + dir +
      "/weave.json --data cao2008/pf_plain_normalized"
      " --fit K_comp_MPa,virtual_tests/shear_pretension_N_mm --points 4 --density coarse"
      " --max-evals 4 --shear-steps 800 -o ";
  ASSERT_EQ(exit_code(std::system((std::string(WOVENFORM_BINARY) + args + dir + "/one 2>" + dir +
                                    "/one.err").c_str())),
            0)
      << text_of(dir + "/one.err");
  ASSERT_EQ(exit_code(std::system((std::string(mpi_env) + WOVENFORM_MPIEXEC +
                                   " -n 2 --oversubscribe " + WOVENFORM_BINARY + args + dir +
                                   "/two >/dev/null 2>" + dir + "/two.err").c_str())),
            0)
      << text_of(dir + "/two.err");
  // evaluations.csv without its last column (wall_s): the same parameters, errors and C.
  auto without_wall = [](const std::string& csv) {
    std::stringstream in(csv), out;
    for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
    return out.str();
  };
  const std::string one = text_of(dir + "/one/evaluations.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 5);  // header and 4 evaluations
  EXPECT_EQ(without_wall(one), without_wall(text_of(dir + "/two/evaluations.csv")));
  const json a = json::parse(text_of(dir + "/one/summary.json"));
  const json b = json::parse(text_of(dir + "/two/summary.json"));
  EXPECT_EQ(a.at("identified"), b.at("identified"));
  EXPECT_EQ(a.at("sensitivity"), b.at("sensitivity"));
}

TEST(MpiRanks, ARankKilledDuringTheRunEndsIt) {
  const std::string dir = tmp_dir("killed");
  const std::string weave = short_weave(dir);
  const std::string cmd = std::string(WOVENFORM_BINARY) + " --quiet --threads 1 meso " + weave +
                          " --density coarse -o " + dir + "/out";
  // mpirun in the background; rank 1 (found by its environment) killed 3 s into the run.
  const std::string script =
      "cd " + dir + " || exit 1; (" + mpi_env + WOVENFORM_MPIEXEC + " -n 2 --oversubscribe " + cmd +
      " >run.out 2>run.err; echo $? >rc) & "
      "victim=; for i in $(seq 1 150); do "
      "for p in $(pgrep -f -- '" + cmd + "'); do "
      "tr '\\0' '\\n' </proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && victim=$p; "
      "done; [ -n \"$victim\" ] && break; sleep 0.2; done; "
      "[ -n \"$victim\" ] || { echo no rank 1 >&2; exit 1; }; sleep 3; kill -9 $victim; "
      "for i in $(seq 1 600); do [ -f rc ] && exit 0; sleep 0.2; done; exit 2";
  std::ofstream(dir + "/kill.sh") << script << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = exit_code(std::system(("bash " + dir + "/kill.sh").c_str()));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(rc, 0) << "mpirun did not end within 2 min of the kill (" << s << " s)";
  EXPECT_NE(std::stoi(text_of(dir + "/rc")), 0) << text_of(dir + "/run.err");
  // No finished run is left behind.
  if (fs::exists(dir + "/out/summary.json")) {
    EXPECT_NE(json::parse(text_of(dir + "/out/summary.json")).value("status", ""), "ok");
  }
  EXPECT_FALSE(fs::exists(dir + "/out/tables.h5"));
}
#endif
