// Kinematic draping time (issue 7 target: < 0.2 s for a 100 x 100 cell hemisphere on one core).
//   wovenform_bench --benchmark_filter=Drape
// Baselines in the same run: the same net on a plane (the algorithm without surface cost) and the
// 10 201 closest-point queries on the hemisphere punch alone.
#include <benchmark/benchmark.h>

#include "macro/drape/fishnet.hpp"
#include "macro/scenes/scene.hpp"
#include "pipelines/drape_output.hpp"

using namespace wovenform::macro;

namespace {
FishnetSpec net_100(Vec3 start) {
  FishnetSpec s;
  s.start = start;
  s.cell_mm =
      1.2;  // 100 cells of 1.2 mm: 120 mm of yarn across the 75 mm punch (to 53 deg from the pole)
  s.i_min = s.j_min = -50;
  s.i_max = s.j_max = 50;
  return s;
}

void Drape_hemisphere_100x100(benchmark::State& state) {
  const HemispherePunchShape punch{{0, 0, 75}, {0, 0, 1}, 75};
  const DrapeSurface surf{[punch](Vec3 x) { return closest(punch, x); }, 0.6};
  const FishnetSpec spec = net_100({0, 0, -1});
  std::size_t cells = 0;
  for (auto _ : state) {
    const Fishnet f = drape_fishnet(surf, spec);
    cells = f.quads.size();
    benchmark::DoNotOptimize(f.x.data());
  }
  state.counters["cells"] = static_cast<double>(cells);
}

void Drape_plane_100x100_baseline(benchmark::State& state) {
  const PlaneShape plane{{0, 0, 0}, {0, 0, 1}};
  const DrapeSurface surf{[plane](Vec3 x) { return closest(plane, x); }, 0.6};
  const FishnetSpec spec = net_100({0, 0, 1});
  for (auto _ : state) {
    const Fishnet f = drape_fishnet(surf, spec);
    benchmark::DoNotOptimize(f.x.data());
  }
}

void Drape_closest_queries_baseline(benchmark::State& state) {
  const HemispherePunchShape punch{{0, 0, 75}, {0, 0, 1}, 75};
  const DrapeSurface surf{[punch](Vec3 x) { return closest(punch, x); }, 0.6};
  for (auto _ : state) {
    double s = 0;
    for (int i = -50; i <= 50; ++i)
      for (int j = -50; j <= 50; ++j) s += surf.at({1.2 * i, 1.2 * j, 5}).distance;
    benchmark::DoNotOptimize(s);
  }
}

void Drape_hemisphere_scene(benchmark::State& state) {
  // the shipped scene (3 mm cells, 50 mm stroke depth), without file output
  const Scene scene =
      load_scene(std::string(WOVENFORM_SOURCE_DIR) + "/data/scenes/hemisphere.json");
  for (auto _ : state) {
    const auto d = wovenform::pipelines::drape_scene(scene);
    benchmark::DoNotOptimize(d.net.x.data());
  }
}
}  // namespace

BENCHMARK(Drape_hemisphere_100x100)->Unit(benchmark::kMillisecond);
BENCHMARK(Drape_plane_100x100_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(Drape_closest_queries_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(Drape_hemisphere_scene)->Unit(benchmark::kMillisecond);
