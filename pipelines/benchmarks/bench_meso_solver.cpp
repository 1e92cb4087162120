// Meso solver cost: time per Newton iteration (assembly, factorization, solve) and per increment
// on a ~30 000-dof mesh, for CHOLMOD and UMFPACK; and the CalculiX ratio on the shared peer case.
//   wovenform_bench --benchmark_filter=Meso
// Mesh: the 2x2 twill cell of the mesher (data/weaves/twill22_carbon.json) when
// WOVENFORM_BENCH_TWILL=1, otherwise a structured periodic block of 30 258 dof (40x40x5).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "meso/mesh/structured_block.hpp"
#include "meso/solver/calculix_peer.hpp"
#include "meso/solver/macro_loads.hpp"

using namespace wovenform::meso;

namespace {
YarnParams carbon() {
  YarnParams p;  // paper section 3: E = 1.1e5 MPa, crushing exponents 1 and 2
  p.E1 = 1.1e5;
  p.E_eps = 10.0;
  p.E0_crush = 1.0e5;
  p.G12 = p.G13 = p.G23 = 5.0;
  return p;
}

void run_increments(benchmark::State& state, LinearSolverKind solver, HexIntegration integ) {
  BlockSpec spec;
  spec.size = {5.0, 5.0, 0.5};
  spec.nx = spec.ny = 40;
  spec.nz = 5;
  const HexMesh mesh = make_structured_block(spec);
  const int pinned = block_node(spec, 20, 20, 2);
  double assembly = 0, factor = 0, solve = 0, wall = 0;
  int iterations = 0, increments = 0;
  for (auto _ : state) {
    MesoModel model(mesh, {carbon()}, Hex8Settings{integ, YarnFrame::fibre, -1.0}, true,
                    [&](const DofMap& d) { return macro_prescribed(d, pinned); });
    NewtonOptions opt;
    opt.increments = 4;
    opt.solver = solver;
    const auto reps = solve_newton(
        model, macro_path([](double l) { return biaxial_H(0.01 * l, 1.0); }), opt);
    for (const auto& r : reps) {
      assembly += r.assembly_s, factor += r.factorization_s, solve += r.solve_s, wall += r.wall_s;
      iterations += r.iterations;
      ++increments;
    }
    state.counters["dof"] = 3.0 * mesh.nodes.size();
    state.counters["elements"] = static_cast<double>(mesh.hexes.size());
  }
  state.counters["iterations_per_increment"] = double(iterations) / increments;
  state.counters["assembly_s_per_iteration"] = assembly / iterations;
  state.counters["factorization_s_per_iteration"] = factor / iterations;
  state.counters["solve_s_per_iteration"] = solve / iterations;
  state.counters["s_per_iteration"] = (assembly + factor + solve) / iterations;
  state.counters["s_per_increment"] = wall / increments;
}
}  // namespace

static void BM_MesoIncrementCholmod(benchmark::State& s) {
  run_increments(s, LinearSolverKind::cholmod, HexIntegration::uniform_strain);
}
static void BM_MesoIncrementUmfpack(benchmark::State& s) {
  run_increments(s, LinearSolverKind::umfpack, HexIntegration::uniform_strain);
}
BENCHMARK(BM_MesoIncrementCholmod)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_MesoIncrementUmfpack)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

/// The shared CalculiX case, refined (40x8x4 elements, 4 305 dof): wall times and agreement.
static void BM_MesoCalculixPeer(benchmark::State& state) {
  if (!calculix_available()) {
    state.SkipWithError("ccx not on PATH (install calculix-ccx)");
    return;
  }
  const std::string dir = (std::filesystem::temp_directory_path() / "wovenform_bench_ccx").string();
  PeerComparison c;
  for (auto _ : state)
    c = compare_with_calculix(40, 8, 4, dir, HexIntegration::full, LinearSolverKind::umfpack);
  state.counters["dof"] = c.dofs;
  state.counters["ours_s"] = c.ours_wall_s;
  state.counters["ccx_s"] = c.ccx_wall_s;
  state.counters["ours_over_ccx"] = c.ours_wall_s / c.ccx_wall_s;
  state.counters["u_diff_rel"] = c.max_u_diff_rel;
  state.counters["R_diff_rel"] = c.reaction_diff_rel;
  state.counters["iterations"] = c.iterations;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_MesoCalculixPeer)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
