// Woven element kernel: nanoseconds per element per step (one core), inline laws and tables
// (bilinear as given, and through their potential); the bending hinges' extra cost per element.
#include <benchmark/benchmark.h>

#include <random>

#include "macro/elements/woven_bending.hpp"
#include "macro/elements/woven_quad4.hpp"
#include "macro/elements/woven_tri3.hpp"
#include "macro/mesh/blank_mesh.hpp"
#include "macro/scenes/scene.hpp"

using namespace wovenform::macro;
using wovenform::lane_count;

namespace {
// n separate elements (4 n nodes) of a sheared, stretched and rumpled 1.5 mm mesh
struct Patch {
  std::vector<QuadRef> ref;
  std::vector<QuadBatch> batch;
  std::vector<std::array<Vec3, 4>> x;
  std::vector<std::array<Vec3, 4>> f;
  std::vector<std::array<int, 4>> quads;
  std::vector<WovenPointState> state;
  explicit Patch(std::size_t n) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (std::size_t e = 0; e < n; ++e) {
      std::array<Vec3, 4> X{{{0, 0, 0}, {1.5, 0, 0}, {1.5, 1.5, 0}, {0, 1.5, 0}}};
      ref.push_back(make_quad_ref(X, 5.18, 5.18));
      std::array<Vec3, 4> y;
      for (int k = 0; k < 4; ++k) y[k] = Vec3{1.01 * X[k].x + 0.3 * X[k].y + u(rng), 0.2 * X[k].x + 1.005 * X[k].y + u(rng), u(rng)};
      x.push_back(y);
      const int k0 = static_cast<int>(4 * e);
      quads.push_back({k0, k0 + 1, k0 + 2, k0 + 3});
    }
    f.resize(n);
    state.resize(n);
    for (std::size_t e = 0; e < n; e += lane_count)
      batch.push_back(make_quad_batch(&ref[e], static_cast<int>(std::min<std::size_t>(lane_count, n - e))));
  }
};

// batched: as the explicit solver runs them (gather of node positions, lane_count elements per
// call, scatter of the forces and states); otherwise one element per call
template <class T, class S>
void run(benchmark::State& state, const T& tension, const S& shear, bool batched) {
  Patch p(static_cast<std::size_t>(state.range(0)));
  const Vec3* nodes = p.x.front().data();
  for (auto _ : state) {
    if (batched) {
      for (std::size_t b = 0; b < p.batch.size(); ++b) {
        const std::size_t e0 = b * lane_count;
        const int count = static_cast<int>(std::min<std::size_t>(lane_count, p.ref.size() - e0));
        quad_batch_forces(p.batch[b], &p.quads[e0], count, nodes, tension, shear, p.f[e0].data(), &p.state[e0]);
      }
    } else {
      for (std::size_t e = 0; e < p.ref.size(); ++e) p.state[e] = quad_forces(p.ref[e], p.x[e].data(), tension, shear, p.f[e].data());
    }
    benchmark::DoNotOptimize(p.state.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["ns_per_element"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)),
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

const WovenMaterial& default_material() {
  static const WovenMaterial mat = load_material(
      {{"tables", "cao2008_plain_glass"}, {"areal_density_g_per_m2", 743}, {"thickness_mm", 1.2}}, "bench.json");
  return mat;
}
const LinearTension inline_tension{32000, 32000};
const PolynomialShear inline_shear{{0.14 * 26.8, 0, -0.5 * 26.8, 0, 1.1 * 26.8}};

void BM_QuadKernel_InlineLaws(benchmark::State& state) { run(state, inline_tension, inline_shear, false); }
void BM_QuadKernel_DefaultTables(benchmark::State& state) {
  run(state, default_material().table_tension(), default_material().table_shear(), false);
}
void BM_QuadBatchKernel_InlineLaws(benchmark::State& state) { run(state, inline_tension, inline_shear, true); }
void BM_QuadBatchKernel_DefaultTables(benchmark::State& state) {
  run(state, default_material().table_tension(), default_material().table_shear(), true);
}
// the tension tables through their potential (what scenes use by default)
void BM_QuadKernel_DefaultTablesPotential(benchmark::State& state) {
  run(state, default_material().potential_tension(), default_material().table_shear(), false);
}
void BM_QuadBatchKernel_DefaultTablesPotential(benchmark::State& state) {
  run(state, default_material().potential_tension(), default_material().table_shear(), true);
}
// The bending hinges of a 150 x 150 mm blank of 1.5 mm quadrilaterals (10 000 elements: two
// edge hinges and two half-weight diagonals per element), rumpled and sheared, per element and
// step; compare with the membrane kernel above (the solver runs both each step).
void BM_BendingHinges(benchmark::State& state) {
  const FabricMesh mesh = mesh_rectangle({150, 150, {0, 0, 0}, 1.5, 0, false});
  const auto hinges = make_bending_hinges(mesh);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Vec3> x;
  for (const Vec3& X : mesh.x0) x.push_back({1.01 * X.x + 0.3 * X.y + u(rng), 0.2 * X.x + 1.005 * X.y + u(rng), 0.002 * X.x * X.x + u(rng)});
  BendingLaw law;
  law.warp = BendingCurve::constant(0.9);
  law.weft = BendingCurve::constant(0.9);
  std::vector<Vec3> f(6 * hinges.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < hinges.size(); ++i) hinge_forces(hinges[i], law, x.data(), &f[6 * i]);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<double>(mesh.quads.size());
  state.counters["ns_per_element"] = benchmark::Counter(static_cast<double>(state.iterations()) * n,
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["hinges_per_element"] = static_cast<double>(hinges.size()) / n;
}
}  // namespace

BENCHMARK(BM_QuadKernel_InlineLaws)->Arg(10000);
BENCHMARK(BM_QuadKernel_DefaultTables)->Arg(10000);
BENCHMARK(BM_QuadBatchKernel_InlineLaws)->Arg(10000);
BENCHMARK(BM_QuadBatchKernel_DefaultTables)->Arg(10000);
BENCHMARK(BM_QuadKernel_DefaultTablesPotential)->Arg(10000);
BENCHMARK(BM_QuadBatchKernel_DefaultTablesPotential)->Arg(10000);
BENCHMARK(BM_BendingHinges);
