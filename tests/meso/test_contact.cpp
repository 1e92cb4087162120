// Verification of yarn contact (meso/contact/yarn_contact): a block pressed on another with
// non-matching meshes (uniform pressure against the closed-form penetration and stress), sliding
// with Coulomb friction (tangential force = mu N), the work of the prescribed displacements
// against stored energy + frictional dissipation, and the projection on a master face.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "meso/contact/yarn_contact.hpp"
#include "meso/mesh/structured_block.hpp"
#include "meso/solver/newton_solver.hpp"

using namespace wovenform::meso;

namespace {
YarnParams soft() {
  YarnParams p;
  p.E1 = 1000;
  p.E_eps = 100;
  p.E0_crush = 0;
  p.G12 = p.G13 = p.G23 = 100;
  return p;
}

struct TwoBlocks {
  HexMesh mesh;
  BlockSpec lo, up;
  int offset = 0;  ///< first node of the upper block
};

/// Lower block [x0, x0+lx] x [0,1] x [0, 0.5], upper [0,1]^2 x [0.5+gap, 1+gap]; different
/// meshes so nodes do not match. Surfaces: top of the lower block, bottom of the upper one.
TwoBlocks two_blocks(double gap, double x0, double lx, int nlo, int nup) {
  TwoBlocks b;
  b.lo.size = {lx, 1, 0.5};
  b.lo.origin = {x0, 0, 0};
  b.lo.nx = nlo, b.lo.ny = 3, b.lo.nz = 2;
  b.up.size = {1, 1, 0.5};
  b.up.origin = {0, 0, 0.5 + gap};
  b.up.nx = b.up.ny = nup, b.up.nz = 2;
  HexMesh lo = make_structured_block(b.lo), up = make_structured_block(b.up);
  b.mesh = lo;
  b.offset = static_cast<int>(lo.nodes.size());
  for (const auto& x : up.nodes) b.mesh.nodes.push_back(x);
  for (size_t e = 0; e < up.hexes.size(); ++e) {
    auto h = up.hexes[e];
    for (int& n : h) n += b.offset;
    b.mesh.hexes.push_back(h);
    b.mesh.hex_yarn.push_back(1);
    b.mesh.hex_fibre_dir.push_back(up.hex_fibre_dir[e]);
    b.mesh.hex_transverse.push_back(up.hex_transverse[e]);
  }
  b.mesh.periodic.clear();
  b.mesh.yarns = {{"lower", YarnFamily::warp}, {"upper", YarnFamily::weft}};
  b.mesh.yarn_surface.assign(2, {});
  for (int j = 0; j < b.lo.ny; ++j)
    for (int i = 0; i < b.lo.nx; ++i) {
      const int k = b.lo.nz;
      b.mesh.yarn_surface[0].push_back(
          {{block_node(b.lo, i, j, k), block_node(b.lo, i + 1, j, k),
            block_node(b.lo, i + 1, j + 1, k), block_node(b.lo, i, j + 1, k)},
           (j * b.lo.nx + i) + (k - 1) * b.lo.nx * b.lo.ny});
    }
  for (int j = 0; j < b.up.ny; ++j)
    for (int i = 0; i < b.up.nx; ++i)
      b.mesh.yarn_surface[1].push_back(
          {{b.offset + block_node(b.up, i, j, 0), b.offset + block_node(b.up, i, j + 1, 0),
            b.offset + block_node(b.up, i + 1, j + 1, 0), b.offset + block_node(b.up, i + 1, j, 0)},
           static_cast<int>(lo.hexes.size()) + j * b.up.nx + i});
  b.mesh.cell_x_mm = b.mesh.cell_y_mm = 1;
  b.mesh.warp_spacing_mm = b.mesh.weft_spacing_mm = 1;
  return b;
}

/// Bottom of the lower block fixed (3 dofs), top of the upper block: x, y, z prescribed.
std::vector<int> prescribe(const TwoBlocks& b, const DofMap& d, int& n_top) {
  std::vector<int> p;
  for (int j = 0; j <= b.lo.ny; ++j)
    for (int i = 0; i <= b.lo.nx; ++i)
      for (int c = 0; c < 3; ++c) p.push_back(d.node_dof(block_node(b.lo, i, j, 0), c));
  n_top = 0;
  for (int j = 0; j <= b.up.ny; ++j)
    for (int i = 0; i <= b.up.nx; ++i, ++n_top)
      for (int c = 0; c < 3; ++c)
        p.push_back(d.node_dof(b.offset + block_node(b.up, i, j, b.up.nz), c));
  return p;
}

void print(const IncrementReport& r) {
  std::printf("  increment %d lambda %.3f: %d iterations (%s), |r| last %.1e N%s\n", r.increment,
              r.load_factor, r.iterations, r.linear_solver.c_str(),
              r.residual_norms.empty() ? 0.0 : r.residual_norms.back(),
              r.converged ? "" : " FAILED");
}
}  // namespace

TEST(ContactProjection, GapAndNormalOfATiltedFace) {
  std::array<Eigen::Vector3d, 4> x = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 0, 0.2),
                                      Eigen::Vector3d(2, 1, 0.2), Eigen::Vector3d(0, 1, 0)};
  double g;
  Eigen::Vector2d xi;
  Eigen::Vector3d n;
  ASSERT_TRUE(YarnContact::project(x, Eigen::Vector3d(1.5, 0.25, 0.05), g, xi, n));
  const Eigen::Vector3d n_exact = Eigen::Vector3d(-0.1, 0, 1).normalized();
  EXPECT_NEAR((n - n_exact).norm(), 0, 1e-12);
  EXPECT_NEAR(g, n_exact.dot(Eigen::Vector3d(1.5, 0.25, 0.05)), 1e-12);
  EXPECT_FALSE(YarnContact::project(x, Eigen::Vector3d(2.5, 0.5, 0.3), g, xi, n));
}

class PressedBlocks : public ::testing::TestWithParam<std::tuple<double, int>> {};

/// Uniform compression through contact: sigma = E3 ln(h'/h) in both blocks, contact pressure
/// p = eps_n (-g + delta/2), closing d = gap + (-g) + 2 (h - h'). Solved for sigma by bisection.
/// Matching meshes (3 x 3 on 3 x 3): exact to the Newton tolerance. Non-matching (4 x 4 slaves
/// on 3 x 3): node-to-surface does not pass the contact patch test, the pressure is not uniform;
/// the total force must still be within 1 %.
TEST_P(PressedBlocks, PressureAndPenetrationAreExact) {
  const auto [ramp, n_up] = GetParam();
  const double gap = 0.01, d = 0.03, eps_n = 2000;
  const bool matching = n_up == 3;
  TwoBlocks b = two_blocks(gap, 0, 1, 3, n_up);
  int n_top = 0;
  MesoModel model(b.mesh, {soft()}, Hex8Settings{}, false,
                  [&](const DofMap& dm) { return prescribe(b, dm, n_top); });
  ContactSettings cs;
  cs.penalty_N_mm3 = eps_n;
  cs.ramp_mm = ramp;
  cs.friction = 0.0;
  cs.periodic = false;
  cs.two_pass = false;
  auto contact = std::make_shared<YarnContact>(b.mesh, cs);
  model.add_form(contact);
  const int n_bottom = (b.lo.nx + 1) * (b.lo.ny + 1);
  auto path = [&](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(3 * (n_bottom + n_top));
    for (int k = 0; k < n_top; ++k) v[3 * (n_bottom + k) + 2] = -d * lambda;
    return v;
  };
  NewtonOptions opt;
  opt.increments = 6;
  opt.solver = LinearSolverKind::umfpack;
  std::printf("[pressed blocks, ramp %.3f mm]\n", ramp);
  solve_newton(model, path, opt, print);
  // Closed form.
  const double E = 100, h = 0.5;
  auto closing = [&](double s) {
    const double pen = s / eps_n - 0.5 * ramp;
    return gap + pen + 2 * h * (1 - std::exp(-s / E));
  };
  double lo = 0, hi = 10;
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (closing(m) < d ? lo : hi) = m;
  }
  const double sigma = 0.5 * (lo + hi);
  double Rz = 0;
  for (int k = 0; k < n_top; ++k) Rz += model.reactions()[model.prescribed()[3 * (n_bottom + k) + 2]];
  const auto& rep = contact->report();
  std::printf("  sigma exact %.6f MPa, reaction %.6f N, contact normal force %.6f N, element "
              "sigma_zz %.6f / %.6f MPa, penetration %.6e mm (exact %.6e)\n",
              sigma, -Rz, rep.normal_force_N, model.stress()[0][0](2, 2),
              model.stress().back()[0](2, 2), rep.max_penetration_mm, sigma / eps_n - 0.5 * ramp);
  EXPECT_NEAR(rep.normal_force_N, -Rz, 1e-4 * sigma);  // equilibrium (tilted normals: 1e-5)
  EXPECT_EQ(rep.active, n_top);
  if (!matching) {
    EXPECT_NEAR(-Rz, sigma, 1e-2 * sigma);
    return;
  }
  EXPECT_NEAR(-Rz, sigma, 1e-4 * sigma);
  for (const auto& s : model.stress()) EXPECT_NEAR(s[0](2, 2), -sigma, 1e-4 * sigma);
  EXPECT_NEAR(rep.max_penetration_mm, sigma / eps_n - 0.5 * ramp, 1e-4 * sigma / eps_n);
}

INSTANTIATE_TEST_SUITE_P(RampAndMesh, PressedBlocks,
                         ::testing::Combine(::testing::Values(0.0, 0.001), ::testing::Values(3, 4)));

/// Press, then slide the upper block along x: once slipping, the tangential reaction is mu times
/// the normal one; the work of the prescribed displacements equals the stored energy (elastic +
/// hourglass + contact penalty) plus the frictional dissipation.
TEST(SlidingBlocks, FrictionForceIsMuNAndEnergyBalances) {
  const double gap = 0.005, d = 0.02, slide = 0.15, mu = 0.3;
  TwoBlocks b = two_blocks(gap, -0.3, 1.6, 5, 4);
  int n_top = 0;
  MesoModel model(b.mesh, {soft()}, Hex8Settings{}, false,
                  [&](const DofMap& dm) { return prescribe(b, dm, n_top); });
  ContactSettings cs;
  cs.penalty_N_mm3 = 2000;
  cs.friction = mu;
  cs.periodic = false;
  cs.two_pass = true;  // both blocks are slaves somewhere: exercises both passes
  auto contact = std::make_shared<YarnContact>(b.mesh, cs);
  model.add_form(contact);
  const int n_bottom = (b.lo.nx + 1) * (b.lo.ny + 1);
  const int np = 3 * (n_bottom + n_top);
  auto path = [&](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(np);
    for (int k = 0; k < n_top; ++k) {
      v[3 * (n_bottom + k) + 2] = -d * std::min(1.0, 3 * lambda);
      v[3 * (n_bottom + k) + 0] = slide * std::max(0.0, (lambda - 1.0 / 3) * 1.5);
    }
    return v;
  };
  NewtonOptions opt;
  opt.increments = 30;
  opt.solver = LinearSolverKind::umfpack;
  // Work of the prescribed displacements, trapezoid over the increments.
  double work = 0;
  Eigen::VectorXd R_old = Eigen::VectorXd::Zero(np), u_old = Eigen::VectorXd::Zero(np);
  std::printf("[sliding blocks, mu %.2f]\n", mu);
  solve_newton(model, path, opt, [&](const IncrementReport& r) {
    if (!r.converged) return print(r);
    Eigen::VectorXd R(np), up = path(r.load_factor);
    for (int k = 0; k < np; ++k) R[k] = model.reactions()[model.prescribed()[k]];
    work += 0.5 * (R + R_old).dot(up - u_old);
    R_old = R, u_old = up;
  });
  double Rx = 0, Rz = 0;
  for (int k = 0; k < n_top; ++k) {
    Rx += model.reactions()[model.prescribed()[3 * (n_bottom + k)]];
    Rz += model.reactions()[model.prescribed()[3 * (n_bottom + k) + 2]];
  }
  const auto& rep = contact->report();
  const double stored = model.internal_energy() + model.form_energy();
  std::printf("  Rx %.6f N, Rz %.6f N, mu |Rz| %.6f N; active %d (slip %d, stick %d); work %.6e "
              "mJ, internal %.6e + contact %.6e + dissipation %.6e = %.6e mJ\n",
              Rx, Rz, mu * std::abs(Rz), rep.active, rep.slipping, rep.sticking, work,
              model.internal_energy(), model.form_energy(), rep.dissipation_mJ,
              stored + rep.dissipation_mJ);
  EXPECT_GT(std::abs(Rz), 0.1);
  // Measured 1.2 % low: the slightly tilted normals of the deformed faces put part of p into x.
  EXPECT_NEAR(std::abs(Rx), mu * std::abs(Rz), 0.02 * mu * std::abs(Rz));
  EXPECT_EQ(rep.sticking, 0);
  EXPECT_GT(rep.dissipation_mJ, 0.5 * work);  // sliding dominates the work
  EXPECT_NEAR(work, stored + rep.dissipation_mJ, 0.02 * work);
}
