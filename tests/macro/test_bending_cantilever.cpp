// Peirce's cantilever: a strip clamped at one end sags under its own weight. The explicit
// solver with the bending hinges, run to rest, against the elastica of the input rigidity.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "macro/solver/explicit_solver.hpp"

using namespace wovenform::macro;

namespace {
/// Tip deflection of a cantilever elastica of length L under its own weight: B theta'' =
/// -q (L - s) cos theta, theta(0) = 0, theta'(L) = 0, with lambda = q L^3 / B (q per unit length
/// and width, B per width). Shooting on theta'(0), RK4. Returns the deflection over L.
double elastica_tip_deflection(double lambda) {
  const int n = 4000;
  auto shoot = [&](double k0, double* deflection) {
    // s in units of L: theta'' = -lambda (1 - s) cos theta
    double th = 0, k = k0, z = 0;
    const double h = 1.0 / n;
    auto acc = [&](double s, double t) { return -lambda * (1 - s) * std::cos(t); };
    for (int i = 0; i < n; ++i) {
      const double s = i * h;
      const double a1 = k, b1 = acc(s, th), z1 = std::sin(th);
      const double a2 = k + 0.5 * h * b1, b2 = acc(s + 0.5 * h, th + 0.5 * h * a1), z2 = std::sin(th + 0.5 * h * a1);
      const double a3 = k + 0.5 * h * b2, b3 = acc(s + 0.5 * h, th + 0.5 * h * a2), z3 = std::sin(th + 0.5 * h * a2);
      const double a4 = k + h * b3, b4 = acc(s + h, th + h * a3), z4 = std::sin(th + h * a3);
      th += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
      k += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
      z += h / 6 * (z1 + 2 * z2 + 2 * z3 + z4);
    }
    if (deflection) *deflection = z;
    return k;  // theta'(L): zero at the solution
  };
  double lo = 0, hi = lambda;  // theta'(0) <= lambda / 2 (the linear value), bracketed generously
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (shoot(mid, nullptr) > 0) hi = mid;
    else lo = mid;
  }
  double z = 0;
  shoot(0.5 * (lo + hi), &z);
  return z;
}

struct Last : SolverObserver {
  std::vector<Vec3> x;
  OutputState state;
  void on_output(const OutputState& s) override {
    x = *s.x;
    state = s;
  }
};
}  // namespace

TEST(BendingCantilever, ElasticaOfTheLinearLimitIsTheBeamFormula) {
  // q L^4 / (8 B): the elastica's check on itself at a small load
  EXPECT_NEAR(elastica_tip_deflection(1e-3), 1e-3 / 8, 1e-3 / 8 * 1e-4);
}

TEST(BendingCantilever, TipDeflectionUnderOwnWeightIsTheElasticaOnTwoMeshes) {
  const double L = 100, W = 10, rho = 7.43e-10, g = 9810;
  const double c = 60;                // bending length [mm] (Peirce): B = rho g c^3
  const double B = rho * g * c * c * c;
  for (double h : {5.0, 2.5}) {
    Model model;
    // the clamp holds the first element (nodes at x <= h) flat: the strip is free beyond x = h
    model.mesh = mesh_rectangle({L + h, W, {0.5 * (L + h), 0, 0}, h, 0, false});
    model.material.linear = {10, 10};  // soft yarns (strain 4e-4 at most here): a larger stable step
    model.material.polynomial.c = {0.05};
    model.material.warp_spacing_mm = 5;
    model.material.weft_spacing_mm = 5;
    model.material.areal_density_t_per_mm2 = rho;
    model.material.bending.warp.rigidity_N_mm = B;
    model.material.bending.weft.rigidity_N_mm = B;
    Clamp root{"root", {}};
    for (std::size_t i = 0; i < model.mesh.x0.size(); ++i)
      if (model.mesh.x0[i].x < h + 1e-9) root.nodes.push_back(static_cast<int>(i));
    model.clamps = {root};
    SolverSettings s;
    s.duration_s = 2.0;
    s.damping_per_s = 25;  // about critical for the first mode (omega1 = 3.5 sqrt(B / rho L^4) = 16/s)
    s.gravity_mm_s2 = {0, 0, -g};
    s.output_count = 4;
    ExplicitSolver solver(model, s);
    Last last;
    const RunSummary sum = solver.run(last);
    double tip = 0;
    int count = 0;
    for (std::size_t i = 0; i < last.x.size(); ++i)
      if (model.mesh.x0[i].x > L + h - 1e-9) tip += -last.x[i].z, ++count;
    tip /= count;
    const double lambda = rho * g * L * L * L / B;
    const double exact = L * elastica_tip_deflection(lambda);
    EXPECT_NEAR(tip, exact, 0.02 * exact) << "h = " << h << " mm, lambda = " << lambda;
    EXPECT_LT(last.state.kinetic_energy_mJ, 1e-6 * std::abs(last.state.external_work_mJ)) << "at rest";
    EXPECT_LT(sum.energy_balance_rel_error_max, 0.01);
    std::cout << "cantilever h = " << h << " mm: tip deflection " << tip << " mm, elastica " << exact
              << " mm (" << 100 * (tip - exact) / exact << " %), " << sum.steps << " steps, "
              << sum.wall_time_s << " s\n";
  }
}
