// Verification of yarn contact (meso/contact/yarn_contact): a block pressed on another with
// non-matching meshes (uniform pressure against the closed-form penetration and stress), sliding
// with Coulomb friction (tangential force = mu N), the work of the prescribed displacements
// against stored energy + frictional dissipation, and the projection on a master face.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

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

class PressedBlocks : public ::testing::TestWithParam<std::tuple<double, int, double>> {};

/// Uniform compression through contact: sigma = E3 ln(h'/h) in both blocks, contact pressure
/// p = eps_n (-g + delta/2), closing d = gap + (-g) + 2 (h - h'). Solved for sigma by bisection.
/// Matching meshes (3 x 3 on 3 x 3): exact to the Newton tolerance. Non-matching (4 x 4 slaves
/// on 3 x 3): node-to-surface does not pass the contact patch test, the pressure is not uniform;
/// the total force must still be within 1 %.
TEST_P(PressedBlocks, PressureAndPenetrationAreExact) {
  const auto [ramp, n_up, ds] = GetParam();
  const double gap = 0.01, d = 0.03, eps_n = 2000;
  const bool matching = n_up == 3;
  TwoBlocks b = two_blocks(gap, 0, 1, 3, n_up);
  int n_top = 0;
  MesoModel model(b.mesh, {soft()}, Hex8Settings{}, false,
                  [&](const DofMap& dm) { return prescribe(b, dm, n_top); });
  ContactSettings cs;
  cs.penalty_N_mm3 = eps_n;
  cs.ramp_mm = ramp;
  cs.stiffening_depth_mm = ds;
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
  std::printf("[pressed blocks, ramp %.3f mm, stiffening depth %.3f mm]\n", ramp, ds);
  solve_newton(model, path, opt, print);
  // Closed form.
  const double E = 100, h = 0.5;
  // penetration at the contact pressure s: s = eps_n (ramp / 2 + d) (linear law) or
  // eps_n (ramp / 2 + ds (exp(d / ds) - 1)) (stiffening law)
  auto penetration = [&](double s) {
    const double x = s / eps_n - 0.5 * ramp;
    return ds > 0 ? ds * std::log1p(x / ds) : x;
  };
  auto closing = [&](double s) { return gap + penetration(s) + 2 * h * (1 - std::exp(-s / E)); };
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
              sigma, -Rz, rep.normal_force_N, model.stresses()[0](2, 2),
              model.stresses().back()(2, 2), rep.max_penetration_mm, penetration(sigma));
  EXPECT_NEAR(rep.normal_force_N, -Rz, 1e-4 * sigma);  // equilibrium (tilted normals: 1e-5)
  EXPECT_EQ(rep.active, n_top);
  if (!matching) {
    EXPECT_NEAR(-Rz, sigma, 1e-2 * sigma);
    return;
  }
  EXPECT_NEAR(-Rz, sigma, 1e-4 * sigma);
  for (const Eigen::Matrix3d& s : model.stresses()) EXPECT_NEAR(s(2, 2), -sigma, 1e-4 * sigma);
  EXPECT_NEAR(rep.max_penetration_mm, penetration(sigma), 1e-4 * sigma / eps_n);
  if (ds > 0) {
    EXPECT_GT(penetration(sigma), 1.5 * ds);  // well into the stiffened range (4.5 k)
  }
}

INSTANTIATE_TEST_SUITE_P(RampMeshAndStiffening, PressedBlocks,
                         ::testing::Combine(::testing::Values(0.0, 0.001), ::testing::Values(3, 4),
                                            ::testing::Values(0.0, 1e-4)));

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

namespace {
/// Energies of a slave point carried at radius rho round the ridge x = z = 0 of two master faces
/// (A: (-1, z 0.3) to the ridge, normal (0.3, 0, 1); B: below, normal (0.3, 0, -1)) from over A
/// round to under B and back, friction off. valley: the faces reversed, so the master body is on
/// the other side and the path runs inside it, under a concave edge where no face projects it.
struct RidgeRun {
  double E0 = 0, E_ridge = 0, E_end = 0, E_max = 0, worst = 0;  ///< [mJ]; worst |E - E0 - W|
  double E_ridge_exact = 0, tangent_error = 0, tangent_scale = 0;
};

RidgeRun carry_round_ridge(bool valley, double rho, double ramp, double ds = 0) {
  HexMesh mesh;
  mesh.nodes = {{-1, -1, 0.3}, {0, -1, 0}, {0, 1, 0}, {-1, 1, 0.3}, {-1, -1, -0.3}, {-1, 1, -0.3}};
  const double h = 1e-3;  // slave: a tiny quad (4 slave nodes of area h^2 / 4) at the path point
  const Eigen::Vector3d corner[4] = {{0, -h / 2, 0}, {0, h / 2, 0}, {h, h / 2, 0}, {h, -h / 2, 0}};
  for (int k = 0; k < 4; ++k) mesh.nodes.push_back(corner[k]);
  if (valley)
    mesh.yarn_surface = {{{{3, 2, 1, 0}, 0}, {{2, 5, 4, 1}, 1}}, {{{6, 7, 8, 9}, 2}}};
  else
    mesh.yarn_surface = {{{{0, 1, 2, 3}, 0}, {{1, 4, 5, 2}, 1}}, {{{6, 7, 8, 9}, 2}}};
  mesh.yarns = {{"master", YarnFamily::warp}, {"slave", YarnFamily::weft}};
  mesh.cell_x_mm = mesh.cell_y_mm = 10;
  ContactSettings cs;
  cs.penalty_N_mm3 = 1e4;
  cs.ramp_mm = ramp;
  cs.stiffening_depth_mm = ds;
  cs.friction = 0;
  cs.periodic = false;
  cs.two_pass = false;  // the slave yarn (index 1) against the master (index 0)
  cs.search_margin_mm = 0.3;
  YarnContact contact(mesh, cs);
  const int n = static_cast<int>(mesh.nodes.size());
  const DriverH H = DriverH::Zero();
  const double y0 = 0.1;
  auto place = [&](double phi) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * n);
    const Eigen::Vector3d c(rho * std::cos(phi), y0, rho * std::sin(phi));
    for (int k = 0; k < 4; ++k) u.segment<3>(3 * (6 + k)) = c;
    return u;
  };
  const double phi0 = 115 * M_PI / 180;  // over face A: its normal is at 73.3 deg
  const int steps = 4000;
  Eigen::VectorXd u_old = place(phi0), f_old = Eigen::VectorXd::Zero(3 * n + 6);
  std::vector<Eigen::Triplet<double>> K;
  RidgeRun r;
  contact.update(u_old, H);
  r.E0 = r.E_max = contact.evaluate(u_old, H, u_old, H, false, f_old, K);
  contact.commit();
  double work = 0;
  for (int i = 1; i <= steps; ++i) {
    const double s = i <= steps / 2 ? double(i) / (steps / 2) : 2 - double(i) / (steps / 2);
    const Eigen::VectorXd u = place(phi0 * (1 - 2 * s));
    Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n + 6);
    contact.update(u, H);
    r.E_end = contact.evaluate(u_old, H, u, H, false, f, K);
    contact.commit();
    work += 0.5 * (f + f_old).head(3 * n).dot(u - u_old);
    r.worst = std::max(r.worst, std::abs(r.E_end - r.E0 - work));
    r.E_max = std::max(r.E_max, r.E_end);
    if (i == steps / 4) r.E_ridge = r.E_end;  // phi = 0: straight out of (or into) the ridge
    u_old = u, f_old = f;
  }
  // At phi = 0 slave node k is rho + its x from the ridge: energy of the penalty law there.
  const double ka = cs.penalty_N_mm3 * h * h / 4;
  for (const Eigen::Vector3d& c : corner) {
    const double g = valley ? -(rho + c.x()) : rho + c.x();
    const double d = -g;
    r.E_ridge_exact += g >= 0  ? ka * std::pow(ramp - g, 3) / (6 * ramp)
                       : ds > 0 ? ka * (ramp * ramp / 6 + 0.5 * ramp * d +
                                        ds * ds * (std::exp(d / ds) - 1) - ds * d)
                                : ka * (ramp * ramp / 6 + 0.5 * g * g - 0.5 * g * ramp);
  }
  // Tangent off the ridge (the normal turns with the slave) against central differences of f,
  // on the slave's own rows (the masters' rows leave out the slide of the closest point along
  // the ridge, of order p / face size, as documented).
  const Eigen::VectorXd u = place(0.3);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n + 6);
  K.clear();
  contact.update(u, H);
  contact.evaluate(u, H, u, H, true, f, K);
  Eigen::SparseMatrix<double> Ks(3 * n + 6, 3 * n + 6);
  Ks.setFromTriplets(K.begin(), K.end());
  const Eigen::MatrixXd Kd(Ks);
  for (int j = 3 * 6; j < 3 * 7; ++j) {  // the dofs of slave node 6
    const double eps = 1e-7;
    Eigen::VectorXd up = u, um = u, fp = Eigen::VectorXd::Zero(3 * n + 6), fm = fp;
    up[j] += eps, um[j] -= eps;
    contact.evaluate(u, H, up, H, false, fp, K);
    contact.evaluate(u, H, um, H, false, fm, K);
    const Eigen::VectorXd col = (fp - fm) / (2 * eps);
    r.tangent_error =
        std::max(r.tangent_error, (col - Kd.col(j)).segment<3>(3 * 6).cwiseAbs().maxCoeff());
    r.tangent_scale = std::max(r.tangent_scale, col.segment<3>(3 * 6).cwiseAbs().maxCoeff());
  }
  std::printf("  %s: E start %.6e, at the ridge %.6e (exact %.6e), end %.6e mJ; worst "
              "|E - E0 - W| %.3e mJ; slave tangent error %.3e of %.3e N/mm\n",
              valley ? "inside, under a valley" : "outside, round a lens tip", r.E0, r.E_ridge,
              r.E_ridge_exact, r.E_end, r.worst, r.tangent_error, r.tangent_scale);
  return r;
}

void expect_continuous_and_conservative(const RidgeRun& r) {
  EXPECT_GT(r.E0, 0.3 * r.E_max);  // the path is in contact over the faces, not only the ridge
  EXPECT_NEAR(r.E_ridge, r.E_ridge_exact, 1e-3 * r.E_ridge_exact);
  EXPECT_NEAR(r.E_end, r.E0, 1e-9 * r.E_max);
  EXPECT_LT(r.worst, 1e-4 * r.E_max);
  EXPECT_LT(r.tangent_error, 1e-5 * r.tangent_scale);
}
}  // namespace

/// Outside a lens tip (two faces meeting at a convex ridge), inside the penalty ramp: the gap is
/// the distance to the closest point of the master surface (the ridge itself between the two
/// faces' normals), so the penalty energy is continuous and the contact forces are its gradient:
/// on the closed path the energy comes back to its start and equals the start plus the work of
/// the forces at every point. A gap that drops when the projection leaves a face (node-to-face
/// only) breaks both.
TEST(ContactRoundALensTip, EnergyIsContinuousAndForcesConservative) {
  expect_continuous_and_conservative(carry_round_ridge(false, 0.05, 0.1));
}

/// Inside a master body under a concave edge (a valley between two faces, where neither face
/// projects the node): the depth is the distance to the edge, continuous with the faces' depths
/// on both sides. Without it the node is not seen there (its energy drops to zero) and is found
/// again deep inside when a face projects it.
TEST(ContactUnderAValley, EnergyIsContinuousAndForcesConservative) {
  expect_continuous_and_conservative(carry_round_ridge(true, 0.03, 0.01));
}

/// The same with the stiffening normal law (depth 0.03 mm at the ridge, three stiffening depths:
/// the stiffness there is e^3 = 20 times the penalty): its force is the gradient of its energy.
TEST(ContactUnderAValley, StiffeningLawIsConservative) {
  const RidgeRun r = carry_round_ridge(true, 0.03, 0.01, 0.01);
  expect_continuous_and_conservative(r);
  EXPECT_GT(r.E_ridge, 2 * carry_round_ridge(true, 0.03, 0.01).E_ridge);  // it did stiffen
}

namespace {
/// Two master faces (yarn 0, six nodes given) and a slave quad of side h (yarn 1, nodes 6-9 at
/// the origin), frictionless node-to-surface contact of the slave against the master only.
struct TwoFacesAndASlave {
  HexMesh mesh;
  ContactSettings cs;
  static constexpr double h = 0.02;
  TwoFacesAndASlave(std::vector<Eigen::Vector3d> master, std::array<int, 4> a,
                    std::array<int, 4> b, double ramp) {
    mesh.nodes = std::move(master);
    const Eigen::Vector3d corner[4] = {
        {0, -h / 2, 0}, {0, h / 2, 0}, {h, h / 2, 0}, {h, -h / 2, 0}};
    for (const auto& c : corner) mesh.nodes.push_back(c);
    mesh.yarn_surface = {{{a, 0}, {b, 1}}, {{{6, 7, 8, 9}, 2}}};
    mesh.yarns = {{"master", YarnFamily::warp}, {"slave", YarnFamily::weft}};
    mesh.cell_x_mm = mesh.cell_y_mm = 10;
    cs.penalty_N_mm3 = 1e4;
    cs.ramp_mm = ramp;
    cs.friction = 0;
    cs.periodic = false;
    cs.two_pass = false;
    cs.search_margin_mm = 0.3;
  }
  int nodes() const { return static_cast<int>(mesh.nodes.size()); }
  /// One accepted step of `contact` from u_old to u (search, evaluation, commit): its force.
  Eigen::VectorXd step(YarnContact& contact, const Eigen::VectorXd& u_old,
                       const Eigen::VectorXd& u) const {
    const DriverH H = DriverH::Zero();
    Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * nodes() + 6);
    std::vector<Eigen::Triplet<double>> K;
    contact.update(u, H);
    contact.evaluate(u_old, H, u, H, false, f, K);
    contact.commit();
    return f;
  }
  /// The force of a contact built afresh at u (every slave examined, no history).
  Eigen::VectorXd fresh_force(const Eigen::VectorXd& u) const {
    const DriverH H = DriverH::Zero();
    YarnContact c(mesh, cs);
    c.update(u, H);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * nodes() + 6);
    std::vector<Eigen::Triplet<double>> K;
    c.evaluate(u, H, u, H, false, f, K);
    return f;
  }
};
}  // namespace

/// Distant slaves are skipped until the nodes have moved enough to bring them into the force
/// window (class comment of YarnContact): the contact that skips them gives, step after step,
/// the forces of a contact built afresh at each state (which examines every slave), as the slave
/// comes from 0.2 mm to a penetration, then the master comes to it, with a Newton-like trial far
/// from the converged state in between. Friction off: the forces depend on the state only.
TEST(ContactSkipsDistantSlaves, ForcesEqualThoseOfAFullExamination) {
  const TwoFacesAndASlave setup(
      {{-1, -1, 0.3}, {0, -1, 0}, {0, 1, 0}, {-1, 1, 0.3}, {-1, -1, -0.3}, {-1, 1, -0.3}},
      {0, 1, 2, 3}, {1, 4, 5, 2}, 0.01);
  const HexMesh& mesh = setup.mesh;
  const ContactSettings& cs = setup.cs;
  const int n = setup.nodes();
  const DriverH H = DriverH::Zero();
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, 0, 1).normalized();  // of face A
  const Eigen::Vector3d foot(-0.5, 0.1, 0.15);                              // on face A
  auto state = [&](double slave_gap, double master_shift) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * n);
    for (int k = 0; k < 4; ++k)
      u.segment<3>(3 * (6 + k)) = foot + slave_gap * normal - Eigen::Vector3d(0, 0, 0);
    for (int k = 0; k < 6; ++k) u.segment<3>(3 * k) = master_shift * normal;
    return u;
  };
  auto fresh_force = [&](const Eigen::VectorXd& u) { return setup.fresh_force(u); };
  YarnContact contact(mesh, cs);
  std::vector<Eigen::Triplet<double>> K;
  Eigen::VectorXd u_old = state(0.2, 0);
  contact.update(u_old, H);
  double worst = 0, scale = 0;
  int first_force = -1, fresh_first_force = -1;
  const int steps = 4000;
  for (int i = 1; i <= steps; ++i) {
    // slave from gap 0.2 to -0.002 in the first half, then the master 0.003 towards it
    const double s = std::min(1.0, 2.0 * i / steps), m = std::max(0.0, 2.0 * i / steps - 1);
    const Eigen::VectorXd u = state(0.2 - 0.202 * s, 0.003 * m);
    if (i % 500 == 0) {  // a trial far from the converged state, not accepted
      const Eigen::VectorXd far = state(-0.001, 0);
      Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * n + 6);
      contact.evaluate(u_old, H, far, H, false, f, K);
      worst = std::max(worst, (f - fresh_force(far)).cwiseAbs().maxCoeff());
    }
    const Eigen::VectorXd f = setup.step(contact, u_old, u);
    const Eigen::VectorXd g = fresh_force(u);
    worst = std::max(worst, (f - g).cwiseAbs().maxCoeff());
    scale = std::max(scale, g.cwiseAbs().maxCoeff());
    if (first_force < 0 && f.norm() > 0) first_force = i;
    if (fresh_first_force < 0 && g.norm() > 0) fresh_first_force = i;
    u_old = u;
  }
  std::printf("  examinations %ld, skipped %ld; force from step %d (full: %d); worst force "
              "difference %.3e of %.3e N\n",
              contact.examinations(), contact.skipped_examinations(), first_force,
              fresh_first_force, worst, scale);
  EXPECT_GT(contact.skipped_examinations(), contact.examinations());  // it does skip
  EXPECT_GT(first_force, 0);
  EXPECT_EQ(first_force, fresh_first_force);
  EXPECT_LT(worst, 1e-9 * scale);
}

/// Faces that cannot come nearer than the hit of a body that projects the node are passed over,
/// the last contact's face examined first (YarnContact::closest). A slave slides at 0.05 mm
/// over a floor towards a wall rising from it (a concave corner of one master body): near the
/// wall the wall is nearer than the floor that still projects the node, and the contact must
/// turn to it, as a contact built afresh (which examines the wall first) finds at every step.
TEST(ContactNearerFace, TheWallTakesOverFromTheFloorThatWasTheLastContact) {
  // wall (normal -x) first, floor (normal +z) second: a fresh contact examines the wall first
  const TwoFacesAndASlave setup(
      {{0, -1, 0}, {0, 1, 0}, {0, 1, 1}, {0, -1, 1}, {-1, -1, 0}, {-1, 1, 0}}, {0, 3, 2, 1},
      {4, 0, 1, 5}, 0.1);
  const HexMesh& mesh = setup.mesh;
  const ContactSettings& cs = setup.cs;
  const double h = TwoFacesAndASlave::h;
  const int n = setup.nodes();
  const DriverH H = DriverH::Zero();
  auto state = [&](double x) {  // slave corners at x - h .. x, 0.05 mm above the floor
    Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * n);
    for (int k = 0; k < 4; ++k) u.segment<3>(3 * (6 + k)) = Eigen::Vector3d(x - h, 0.1, 0.05);
    return u;
  };
  auto fresh_force = [&](const Eigen::VectorXd& u) { return setup.fresh_force(u); };
  YarnContact contact(mesh, cs);
  Eigen::VectorXd u_old = state(-0.5), f;
  contact.update(u_old, H);
  double worst = 0, scale = 0;
  const int steps = 1000;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::VectorXd u = state(-0.5 + 0.49 * i / steps);
    f = setup.step(contact, u_old, u);
    const Eigen::VectorXd g = fresh_force(u);
    worst = std::max(worst, (f - g).cwiseAbs().maxCoeff());
    scale = std::max(scale, g.cwiseAbs().maxCoeff());
    u_old = u;
  }
  // At the end the slave's right corners are 0.01 mm from the wall, the left ones 0.03 mm: all
  // nearer to it than to the floor (0.05 mm): forces along -x, p(g) of the ramp law.
  const double ka = cs.penalty_N_mm3 * h * h / 4, d = cs.ramp_mm;
  double expected = 0;
  for (double g : {0.03, 0.03, 0.01, 0.01}) expected += ka * (d - g) * (d - g) / (2 * d);
  Eigen::Vector3d F = Eigen::Vector3d::Zero();  // on the slave: minus its internal force
  for (int k = 0; k < 4; ++k) F -= f.segment<3>(3 * (6 + k));
  std::printf("  force on the slave at the end (%.4e, %.4e, %.4e) N, expected (%.4e, 0, 0); "
              "worst difference from a fresh contact %.3e of %.3e N\n",
              F.x(), F.y(), F.z(), -expected, worst, scale);
  EXPECT_NEAR(F.x(), -expected, 1e-9 * expected);
  EXPECT_NEAR(F.z(), 0.0, 1e-9 * expected);
  EXPECT_LT(worst, 1e-9 * scale);
}
