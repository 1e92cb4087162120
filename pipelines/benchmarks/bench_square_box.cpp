// The whole square box (shipped scene) at two mesh sizes and one or two threads: wall time,
// steps, and the time per step split into elements, contact and the rest. One run per case.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "common/config.hpp"
#include "pipelines/form_output.hpp"

namespace {
void BM_SquareBox(benchmark::State& state) {
  const double h = static_cast<double>(state.range(0)) / 10.0;
  const int threads = static_cast<int>(state.range(1));
  namespace fs = std::filesystem;
  const std::string dir = (fs::temp_directory_path() / ("wovenform_bench_box_" + std::to_string(state.range(0)) + "_" + std::to_string(threads))).string();
  fs::create_directories(dir);
  nlohmann::json scene = wovenform::common::parse_json_file(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/square_box.json");
  scene["mesh"]["element_size_mm"] = h;
  scene["output"]["xdmf"] = false;
  scene["output"]["png"] = false;
  std::ofstream(dir + "/box.json") << scene.dump(2);
  nlohmann::json s;
  for (auto _ : state) s = wovenform::pipelines::run_form(dir + "/box.json", dir + "/out", threads, true);
  const double steps = s["steps"], elements = s["elements"];
  state.counters["elements"] = elements;
  state.counters["steps"] = steps;
  state.counters["threads"] = threads;
  state.counters["wall_s"] = s["wall_time_s"].get<double>();
  state.counters["us_per_step_elements"] = 1e6 * s["time_split_s"]["elements"].get<double>() / steps;
  state.counters["us_per_step_contact"] = 1e6 * s["time_split_s"]["contact"].get<double>() / steps;
  state.counters["us_per_step_rest"] = 1e6 * s["time_split_s"]["rest"].get<double>() / steps;
  state.counters["ns_per_element_step"] = s["ns_per_element_step"].get<double>();
  state.counters["energy_balance"] = s["energy_balance_rel_error"].get<double>();
  state.counters["kinetic_to_internal"] = s["kinetic_to_internal_max"].get<double>();
}
}  // namespace

// element size in tenths of mm, threads
BENCHMARK(BM_SquareBox)->Args({50, 1})->Args({30, 1})->Args({30, 2})->Args({15, 2})->Iterations(1)->Unit(benchmark::kSecond);
