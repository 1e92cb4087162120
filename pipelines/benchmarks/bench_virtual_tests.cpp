// Cost of the explicit quasi-static virtual tests: one equibiaxial ray (friction 0.2, 1 %) on the
// shipped cells, time per step and where it goes (hexahedra + contact evaluation, pair search,
// mass updates).
//   wovenform_bench --benchmark_filter=VirtualTest
// The whole table set of a weave (7 rays + shear, 2 threads) is `wovenform meso WEAVE`, whose
// summary.json gives the wall time per load case.
#include <benchmark/benchmark.h>

#include <string>

#include "common/config.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

using namespace wovenform;
using namespace wovenform::meso;

namespace {
void explicit_ray(benchmark::State& state, const std::string& weave, const std::string& density) {
  const std::string path = std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/" + weave + ".json";
  const auto doc = common::load_validated(path, common::schema_dir() + "/weave.schema.json");
  const CellResult cell = mesh_cell(with_density(weave_from_json(doc, path), density), path);
  VirtualTestSpec spec = virtual_tests_from_json(doc, path);
  spec.max_strain = 0.01;
  spec.explicit_biaxial.steps = 2000;
  spec.explicit_biaxial.hold_fraction = 0;
  LoadCaseResult r;
  for (auto _ : state) r = run_biaxial(cell.mesh, spec, 1.0);
  if (!r.ok) state.SkipWithError(r.diagnosis.c_str());
  state.counters["dof"] = r.dof;
  state.counters["elements"] = static_cast<double>(cell.mesh.hexes.size());
  state.counters["steps"] = r.explicit_steps;
  state.counters["ms_per_step"] = 1e3 * r.wall_s / r.explicit_steps;
  state.counters["evaluation_share"] = r.assembly_s / r.wall_s;
  state.counters["search_share"] = r.contact_search_s / r.wall_s;
  state.counters["T11_N_end"] = r.t11_N.back();
}
}  // namespace

BENCHMARK_CAPTURE(explicit_ray, plain_coarse, "plain_glass", "coarse")
    ->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(explicit_ray, plain_default, "plain_glass", "default")
    ->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(explicit_ray, twill_default, "twill22_carbon", "default")
    ->Unit(benchmark::kSecond)->Iterations(1);
