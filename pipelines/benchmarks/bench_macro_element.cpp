// Woven element kernel: nanoseconds per element per step (one core), inline laws and tables.
#include <benchmark/benchmark.h>

#include <random>

#include "macro/elements/woven_quad4.hpp"
#include "macro/elements/woven_tri3.hpp"
#include "macro/scenes/scene.hpp"

using namespace wovenform::macro;

namespace {
struct Patch {
  std::vector<QuadRef> ref;
  std::vector<std::array<Vec3, 4>> x;
  std::vector<std::array<Vec3, 4>> f;
  explicit Patch(std::size_t n) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (std::size_t e = 0; e < n; ++e) {
      std::array<Vec3, 4> X{{{0, 0, 0}, {1.5, 0, 0}, {1.5, 1.5, 0}, {0, 1.5, 0}}};
      ref.push_back(make_quad_ref(X, 5.18, 5.18));
      std::array<Vec3, 4> y;
      for (int k = 0; k < 4; ++k) y[k] = Vec3{1.01 * X[k].x + 0.3 * X[k].y + u(rng), 0.2 * X[k].x + 1.005 * X[k].y + u(rng), u(rng)};
      x.push_back(y);
    }
    f.resize(n);
  }
};

template <class T, class S>
void run(benchmark::State& state, const T& tension, const S& shear) {
  Patch p(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    for (std::size_t e = 0; e < p.ref.size(); ++e) {
      const auto s = quad_forces(p.ref[e], p.x[e].data(), tension, shear, p.f[e].data());
      benchmark::DoNotOptimize(s);
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["ns_per_element"] = benchmark::Counter(static_cast<double>(state.iterations() * state.range(0)),
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_QuadKernel_InlineLaws(benchmark::State& state) {
  run(state, LinearTension{32000, 32000}, PolynomialShear{{0.14 * 26.8, 0, -0.5 * 26.8, 0, 1.1 * 26.8}});
}
void BM_QuadKernel_DefaultTables(benchmark::State& state) {
  nlohmann::json m = {{"tables", "cao2008_plain_glass"}, {"areal_density_g_per_m2", 743}, {"thickness_mm", 1.2}};
  static const WovenMaterial mat = load_material(m, "bench.json");
  run(state, mat.table_tension(), mat.table_shear());
}
}  // namespace

BENCHMARK(BM_QuadKernel_InlineLaws)->Arg(10000);
BENCHMARK(BM_QuadKernel_DefaultTables)->Arg(10000);
