// Kinematic (fishnet) draping: verification against exact answers.
//  - plane: the lattice itself, zero shear;
//  - cylinder (developable): zero shear with the yarns along the axis, O(h^2) -> 0 when oblique;
//  - sphere: the symmetries of the net, zero crossing angle change on the generators, maximum on
//    the diagonals, and the Chebyshev-net equation omega_uv = -K sin(omega) (Hazzidakis; K = 1/R^2,
//    omega = pi/2 - gamma, u, v arc lengths along the yarns) integrated independently;
//  - refinement: the shear at a fixed point converges at second order;
//  - a triangulated sphere gives the analytic sphere's field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "common/errors.hpp"
#include "macro/drape/fishnet.hpp"

using namespace wovenform::macro;

namespace {
constexpr double deg = 180 / std::numbers::pi;

template <class S>
DrapeSurface surface_of(S shape, double offset = 0) {
  return {[shape](Vec3 x) { return closest(shape, x); }, offset};
}

FishnetSpec square_spec(Vec3 start, double h, int n) {
  FishnetSpec s;
  s.start = start;
  s.cell_mm = h;
  s.i_min = s.j_min = -n;
  s.i_max = s.j_max = n;
  return s;
}

std::map<std::pair<int, int>, double> gamma_by_cell(const Fishnet& f) {
  std::map<std::pair<int, int>, double> m;
  for (std::size_t c = 0; c < f.quads.size(); ++c)
    m[{f.cell_ij[c][0], f.cell_ij[c][1]}] = f.gamma_rad[c];
  return m;
}

double max_abs_gamma(const Fishnet& f) {
  double g = 0;
  for (double v : f.gamma_rad) g = std::max(g, std::abs(v));
  return g;
}

/// Independent reference: omega_uv = -K sin(omega), omega = pi/2 on u = 0 and v = 0, on a grid of
/// step k (arc length); returns gamma = pi/2 - omega at (u, v) = (m k, m k) for m = 0..n.
std::vector<double> chebyshev_sphere_diagonal(double K, double k, int n) {
  std::vector<std::vector<double>> w(
      static_cast<std::size_t>(n + 1),
      std::vector<double>(static_cast<std::size_t>(n + 1), 0.5 * std::numbers::pi));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double pred = w[i + 1][j] + w[i][j + 1] - w[i][j];
      const double mid = 0.25 * (w[i][j] + w[i + 1][j] + w[i][j + 1] + pred);
      w[i + 1][j + 1] = pred - k * k * K * std::sin(mid);
    }
  std::vector<double> g;
  for (int m = 0; m <= n; ++m) g.push_back(0.5 * std::numbers::pi - w[m][m]);
  return g;
}

/// Shear of the net at the node (i, i) on the diagonal: from the centred yarn tangents there.
double node_gamma(const Fishnet& f, int i, int j) {
  std::map<std::pair<int, int>, Vec3> x;
  for (std::size_t k = 0; k < f.x.size(); ++k) x[{f.node_ij[k][0], f.node_ij[k][1]}] = f.x[k];
  const Vec3 t1 = x.at({i + 1, j}) - x.at({i - 1, j}), t2 = x.at({i, j + 1}) - x.at({i, j - 1});
  return std::asin(dot(t1, t2) / (norm(t1) * norm(t2)));
}
}  // namespace

TEST(Drape, PlaneGivesTheFlatLatticeWithoutShear) {
  const auto s = surface_of(PlaneShape{{0, 0, 0}, {0, 0, 1}});
  FishnetSpec spec = square_spec({3, -2, 0.4}, 2.5, 8);
  spec.warp_dir = {std::cos(0.5), std::sin(0.5), 0.3};  // any tangent direction; weft at 90 deg
  spec.weft_dir = {-std::sin(0.5), std::cos(0.5), 0};
  const Fishnet f = drape_fishnet(s, spec);
  ASSERT_EQ(f.quads.size(), 16u * 16u);
  EXPECT_EQ(f.unplaced_nodes, 0u);
  EXPECT_LT(max_abs_gamma(f), 1e-10);
  for (std::size_t k = 0; k < f.x.size(); ++k) {
    const double i = f.node_ij[k][0], j = f.node_ij[k][1];
    const Vec3 expect = Vec3{3, -2, 0} + 2.5 * i * f.warp_dir + 2.5 * j * f.weft_dir;
    EXPECT_LT(norm(f.x[k] - expect), 1e-9);
  }
  for (double e : f.yarn_strain_max) EXPECT_LT(e, 1e-12);
}

TEST(Drape, CylinderIsDevelopableNoShear) {
  // yarns along the axis and around it: straight lines and circles, zero shear to round-off
  const auto s = surface_of(CylinderShape{{0, 0, 0}, {1, 0, 0}, 40.0});
  const Fishnet f = drape_fishnet(s, square_spec({0, 0, 45}, 2.0, 20));
  ASSERT_EQ(f.quads.size(), 40u * 40u);
  EXPECT_LT(max_abs_gamma(f) * deg, 1e-8);
  for (const Vec3& p : f.x) EXPECT_NEAR(std::hypot(p.y, p.z), 40.0, 1e-9);
  for (double e : f.yarn_strain_max) EXPECT_LT(e, 1e-9);
}

TEST(Drape, ObliqueCylinderStaysUnsheared) {
  // yarns at +-30 deg to the axis: helices; every cell keeps its right angle (isometric net)
  const auto s = surface_of(CylinderShape{{0, 0, 0}, {1, 0, 0}, 40.0});
  for (double h : {4.0, 1.0}) {
    FishnetSpec spec = square_spec({0, 0, 40}, h, static_cast<int>(48 / h));
    spec.warp_dir = {std::cos(0.5236), std::sin(0.5236), 0};
    spec.weft_dir = {-std::sin(0.5236), std::cos(0.5236), 0};
    const Fishnet f = drape_fishnet(s, spec);
    EXPECT_EQ(f.unplaced_nodes, 0u);
    EXPECT_LT(max_abs_gamma(f) * deg, 1e-7) << "h = " << h;
  }
}

TEST(Drape, SphereSymmetricZeroOnGeneratorsMaxOnDiagonals) {
  const double R = 75;
  const auto s = surface_of(SphereShape{{0, 0, 0}, R}, 0.6);
  const Fishnet f = drape_fishnet(s, square_spec({0, 0, -R}, 2.0, 30));
  ASSERT_EQ(f.quads.size(), 60u * 60u);
  const auto g = gamma_by_cell(f);
  double gmax = 0;
  std::pair<int, int> at{0, 0};
  for (const auto& [ij, v] : g) {
    const auto [i, j] = ij;
    EXPECT_NEAR(g.at({-i - 1, j}), -v, 1e-9);  // mirror about the weft generator's plane
    EXPECT_NEAR(g.at({i, -j - 1}), -v, 1e-9);  // mirror about the warp generator's plane
    EXPECT_NEAR(g.at({j, i}), v, 1e-9);        // warp <-> weft
    if (std::abs(v) > gmax) {
      gmax = std::abs(v);
      at = ij;
    }
  }
  EXPECT_EQ(std::abs(2 * at.first + 1), std::abs(2 * at.second + 1)) << "maximum off the diagonals";
  // along each ring max(|i|,|j|) = m the diagonal cell has the largest shear
  for (int m = 2; m < 30; ++m)
    for (int i = 0; i < m; ++i) EXPECT_LE(std::abs(g.at({i, m})), std::abs(g.at({m, m})) + 1e-12);
  // on the generators (meridians of the start directions) the yarns keep crossing at 90 deg
  for (int i = 1; i < 30; ++i) {
    EXPECT_LT(std::abs(node_gamma(f, i, 0)), 1e-10);
    EXPECT_LT(std::abs(node_gamma(f, 0, i)), 1e-10);
  }
  EXPECT_GT(gmax * deg, 10.0);  // not trivially flat
}

TEST(Drape, SphereFollowsTheChebyshevNetEquationAndConvergesAtSecondOrder) {
  const double R = 75, u = 36;  // compare at the diagonal node u = v = 36 mm (arc length)
  const auto s = surface_of(SphereShape{{0, 0, 0}, R});
  const std::vector<double> ref = chebyshev_sphere_diagonal(1 / (R * R), 0.05, 720);
  const double g_ref = ref.back();
  std::vector<double> err;
  for (double h : {4.0, 2.0, 1.0}) {
    // a chord h spans the arc 2 R asin(h / 2R) along the generators; pick n so the node is at u
    const int n = static_cast<int>(std::lround(u / h));
    const Fishnet f = drape_fishnet(s, square_spec({0, 0, -R}, h, n + 1));
    err.push_back(std::abs(node_gamma(f, n, n) - g_ref));
  }
  std::printf(
      "sphere R 75, node u = v = 36 mm: Chebyshev-net reference %.4f deg; |fishnet - ref| h=4,2,1: "
      "%.2e %.2e %.2e deg\n",
      g_ref * deg, err[0] * deg, err[1] * deg, err[2] * deg);
  EXPECT_GT(g_ref * deg, 5.0);
  EXPECT_LT(err.back() * deg, 0.05) << "reference " << g_ref * deg << " deg";
  EXPECT_GT(err[0] / err[1], 3.0);
  EXPECT_GT(err[1] / err[2], 3.0);
}

TEST(Drape, TriangulatedSphereMatchesTheAnalyticOne) {
  const double R = 60;
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
  const int nt = 120, np = 240;  // lower half sphere, latitude/longitude grid
  nodes.push_back({0, 0, -R});
  for (int a = 1; a <= nt / 2; ++a) {
    const double th = std::numbers::pi * a / nt;
    for (int b = 0; b < np; ++b) {
      const double ph = 2 * std::numbers::pi * b / np;
      nodes.push_back(
          {R * std::sin(th) * std::cos(ph), R * std::sin(th) * std::sin(ph), -R * std::cos(th)});
    }
  }
  auto ring = [&](int a, int b) { return 1 + (a - 1) * np + (b % np); };
  for (int b = 0; b < np; ++b) tris.push_back({0, ring(1, b + 1), ring(1, b)});
  for (int a = 1; a < nt / 2; ++a)
    for (int b = 0; b < np; ++b) {
      tris.push_back({ring(a, b), ring(a, b + 1), ring(a + 1, b + 1)});
      tris.push_back({ring(a, b), ring(a + 1, b + 1), ring(a + 1, b)});
    }
  const TriangulatedShape tri = make_triangulated(nodes, tris, 10.0, "test sphere");
  const Fishnet ft = drape_fishnet(surface_of(tri), square_spec({0, 0, -R - 1}, 3.0, 12));
  const Fishnet fa =
      drape_fishnet(surface_of(SphereShape{{0, 0, 0}, R}), square_spec({0, 0, -R - 1}, 3.0, 12));
  ASSERT_EQ(ft.quads.size(), fa.quads.size());
  double d = 0;
  for (std::size_t c = 0; c < fa.quads.size(); ++c)
    d = std::max(d, std::abs(ft.gamma_rad[c] - fa.gamma_rad[c]));
  EXPECT_LT(d * deg, 0.5) << "max analytic " << max_abs_gamma(fa) * deg;
}

TEST(Drape, NetStopsWhereTheSurfaceEndsOrTheRegionIsLeft) {
  const double R = 50;
  const auto s = surface_of(SphereShape{{0, 0, 0}, R});
  FishnetSpec spec = square_spec({0, 0, -R}, 2.0, 60);  // 120 mm geodesic: beyond the equator
  spec.keep = [](int, int, Vec3 p) { return p.z < -20; };
  const Fishnet f = drape_fishnet(s, spec);
  EXPECT_GT(f.quads.size(), 100u);
  EXPECT_GT(f.unplaced_nodes, 0u);
  for (const Vec3& p : f.x) EXPECT_LT(p.z, -20);
  // the start node outside the region, or a start direction along the normal, is bad input
  spec.keep = [](int, int, Vec3 p) { return p.z > 0; };
  EXPECT_THROW(drape_fishnet(s, spec), wovenform::common::InputError);
  spec.keep = nullptr;
  spec.warp_dir = {0, 0, 1};
  EXPECT_THROW(drape_fishnet(s, spec), wovenform::common::InputError);
}

TEST(Drape, ShearMinimisingRotationIsAMinimiser) {
  // a 50 x 80 mm rectangle on a sphere: the returned rotation is no worse than any on a 1 deg grid
  const auto s = surface_of(SphereShape{{0, 0, 0}, 60.0});
  FishnetSpec spec = square_spec({0, 0, -60}, 2.5, 24);
  spec.keep = [](int, int, Vec3 p) { return std::abs(p.x) < 25 && std::abs(p.y) < 40; };
  auto cost = [&](double phi) {
    FishnetSpec sp = spec;
    sp.warp_dir = {std::cos(phi), std::sin(phi), 0};
    sp.weft_dir = {-std::sin(phi), std::cos(phi), 0};
    const Fishnet f = drape_fishnet(s, sp);
    double j = 0;
    for (double g : f.gamma_rad) j += g * g;
    return j / static_cast<double>(f.gamma_rad.size());
  };
  const double phi = shear_minimising_rotation(s, spec);
  EXPECT_LE(std::abs(phi) * deg, 45.0 + 1e-9);
  const double best = cost(phi);
  double worst = 0;
  for (int k = -45; k <= 45; ++k) {
    EXPECT_LE(best, cost(k / deg) * (1 + 1e-6)) << "phi = " << phi * deg << " deg, grid " << k;
    worst = std::max(worst, cost(k / deg));
  }
  EXPECT_GT(worst, 1.2 * best);  // the choice matters on this patch
}
