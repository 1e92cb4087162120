/// Mesh time of the shipped unit cells (target < 5 s each on one core), geometry, HexMesh and checks.
#include <benchmark/benchmark.h>

#include "meso/geometry/weave_spec.hpp"
#include "meso/geometry/yarn_geometry.hpp"
#include "meso/mesh/cell_mesh.hpp"

namespace {
void mesh_cell(benchmark::State& state, const char* name) {
  namespace wm = wovenform::meso;
  const auto spec =
      wm::load_weave(std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/" + name + ".json");
  std::size_t nodes = 0;
  for (auto _ : state) {
    const auto cell = wm::mesh_cell(spec, name);  // geometry, mesh and its checks
    nodes = cell.mesh.nodes.size();
    benchmark::DoNotOptimize(cell.mesh.nodes.data());
  }
  state.counters["nodes"] = static_cast<double>(nodes);
}
}  // namespace

BENCHMARK_CAPTURE(mesh_cell, twill22_carbon, "twill22_carbon")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(mesh_cell, plain_glass, "plain_glass")->Unit(benchmark::kMillisecond);
