// Verification of the Newton solver on Dirichlet problems: logarithmic fibre strain in uniaxial
// stretch, patch test on distorted hexahedra, hourglass control under a point load,
// non-convergence (last state kept) and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "meso/mesh/structured_block.hpp"
#include "meso/solver/newton_solver.hpp"

using namespace wovenform::meso;
using wovenform::common::InputError;
using wovenform::common::NumericalError;

namespace {
YarnParams yarn() {
  YarnParams p;
  p.E1 = 1.1e5;
  p.E_eps = 10.0;
  p.E0_crush = 2.0e4;
  p.nu12 = 0.3;
  p.nu13 = 0.3;
  p.G12 = p.G13 = p.G23 = 5.0;
  return p;
}
void print(const IncrementReport& r) {
  std::printf("  increment %d lambda %.4f: %d iterations, |r| =", r.increment, r.load_factor,
              r.iterations);
  for (double x : r.residual_norms) std::printf(" %.1e", x);
  std::printf(" N, %.2e s\n", r.wall_s);
}
}  // namespace

class UniaxialStretch
    : public ::testing::TestWithParam<std::tuple<HexIntegration, LinearSolverKind>> {};

/// One element, fibres along x, stretched to 10 % with free lateral faces: sigma11 = E1 ln(1.1)
/// (the integrated midpoint increments give the logarithmic strain, eq. 3.8).
TEST_P(UniaxialStretch, FibreStressIsE1TimesLogStrain) {
  const auto [integration, solver] = GetParam();
  BlockSpec spec;
  const HexMesh mesh = make_structured_block(spec);
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j) p.push_back(d.node_dof(block_node(spec, 0, j, k), 0));
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j) p.push_back(d.node_dof(block_node(spec, 1, j, k), 0));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 0), 1));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 0), 2));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 1), 1));
    p.push_back(d.node_dof(block_node(spec, 0, 1, 0), 2));
    return p;
  };
  MesoModel model(mesh, {yarn()}, Hex8Settings{integration, YarnFrame::fibre, -1.0}, false,
                  prescribe);
  auto path = [](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(12);
    v.segment<4>(4).setConstant(0.1 * lambda);
    return v;
  };
  NewtonOptions opt;
  opt.solver = solver;
  std::printf("[uniaxial %s/%s]\n", to_string(integration).c_str(), to_string(solver).c_str());
  const auto reps = solve_newton(model, path, opt, print);
  const Eigen::Matrix3d& s = model.stresses()[0];
  const double expected = 1.1e5 * std::log(1.1);
  std::printf("  sigma11 = %.6f MPa, E1 ln(1.1) = %.6f MPa (E1 * 0.1 = %.1f), sigma22 = %.2e\n",
              s(0, 0), expected, 1.1e4, s(1, 1));
  EXPECT_NEAR(s(0, 0), expected, 1e-4 * expected);
  EXPECT_LT(std::abs(s(1, 1)) + std::abs(s(2, 2)), 1e-6 * expected);
  EXPECT_EQ(reps.size(), 10u);
  // The lateral contraction really happened (nu12 = 0.3): the problem is not trivially 1-D.
  const Eigen::VectorXd u = model.displacements();
  EXPECT_LT(u[3 * block_node(spec, 1, 1, 0) + 1], -0.02);
}

INSTANTIATE_TEST_SUITE_P(
    Options, UniaxialStretch,
    ::testing::Combine(::testing::Values(HexIntegration::uniform_strain, HexIntegration::full),
                       ::testing::Values(LinearSolverKind::cholmod, LinearSolverKind::umfpack)));

class PatchTest : public ::testing::TestWithParam<HexIntegration> {};

/// Distorted 3x3x3 block, boundary nodes on an affine large-deformation field, interior nodes
/// free: the interior nodes must follow the field and the stress must be uniform.
TEST_P(PatchTest, DistortedHexahedraReproduceHomogeneousDeformation) {
  BlockSpec spec;
  spec.size = {3, 2, 1.5};
  spec.nx = spec.ny = spec.nz = 3;
  spec.fibre = Eigen::Vector3d(1, 0.4, 0.2);
  spec.transverse = Eigen::Vector3d(0, 1, 0);
  HexMesh mesh = make_structured_block(spec);
  std::vector<int> interior;
  for (int k = 1; k < 3; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 3; ++i) {
        const int n = block_node(spec, i, j, k);
        interior.push_back(n);
        mesh.nodes[n] += Eigen::Vector3d(0.23 * ((i + 2 * j) % 3 - 1), 0.15 * ((j + k) % 2 - 0.5),
                                         0.11 * ((i * k) % 3 - 1));
      }
  Eigen::Matrix3d H;
  H << 0.06, 0.10, -0.03, 0.02, -0.04, 0.05, 0.03, -0.08, 0.02;
  std::vector<int> boundary;
  for (int n = 0; n < static_cast<int>(mesh.nodes.size()); ++n)
    if (std::find(interior.begin(), interior.end(), n) == interior.end()) boundary.push_back(n);
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (int n : boundary)
      for (int i = 0; i < 3; ++i) p.push_back(d.node_dof(n, i));
    return p;
  };
  MesoModel model(mesh, {yarn()}, Hex8Settings{GetParam(), YarnFrame::fibre, -1.0}, false,
                  prescribe);
  auto path = [&](double lambda) {
    Eigen::VectorXd v(3 * boundary.size());
    for (size_t b = 0; b < boundary.size(); ++b)
      v.segment<3>(3 * b) = lambda * H * mesh.nodes[boundary[b]];
    return v;
  };
  NewtonOptions opt;
  opt.increments = 5;
  opt.tol_residual = 1e-12;  // the yarn's E1/G ~ 2e4 amplifies the residual into the solution
  solve_newton(model, path, opt);
  const Eigen::VectorXd u = model.displacements();
  double err = 0;
  for (int n : interior) err = std::max(err, (u.segment<3>(3 * n) - H * mesh.nodes[n]).norm());
  double spread = 0;
  const Eigen::Matrix3d s0 = model.stresses()[0];
  for (const Eigen::Matrix3d& s : model.stresses()) spread = std::max(spread, (s - s0).norm());
  std::printf("[patch %s] max interior node error %.2e mm, stress spread %.2e MPa of %.3e MPa\n",
              to_string(GetParam()).c_str(), err, spread, s0.norm());
  EXPECT_LT(err, 1e-9);
  EXPECT_LT(spread, 1e-8 * s0.norm());
  EXPECT_GT(s0.norm(), 100.0);
}

INSTANTIATE_TEST_SUITE_P(Options, PatchTest,
                         ::testing::Values(HexIntegration::uniform_strain, HexIntegration::full));

namespace {
struct PointLoadResult {
  bool converged = false;
  double hg_ratio = 0;     // hourglass energy / internal energy
  double checkerboard = 0; // hourglass amplitude of the top surface / indentation depth
  std::string error;
};
/// 6x6x1 yarn block (fibres along x) stretched by 1 % between its x faces, bottom face held in
/// z, the centre top node pushed down by 0.05 mm (a crossing yarn): the point load excites the
/// checkerboard (hourglass) modes of one-point hexahedra.
PointLoadResult point_load(double hourglass_modulus) {
  BlockSpec spec;
  spec.size = {3, 3, 0.5};
  spec.nx = spec.ny = 6;
  spec.nz = 1;
  const HexMesh mesh = make_structured_block(spec);
  const int centre = block_node(spec, 3, 3, 1);
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (int k = 0; k <= 1; ++k)
      for (int j = 0; j <= 6; ++j)
        for (int i : {0, 6}) p.push_back(d.node_dof(block_node(spec, i, j, k), 0));
    for (int j = 0; j <= 6; ++j)
      for (int i = 0; i <= 6; ++i) p.push_back(d.node_dof(block_node(spec, i, j, 0), 2));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 0), 1));
    p.push_back(d.node_dof(block_node(spec, 6, 0, 0), 1));
    p.push_back(d.node_dof(centre, 2));
    return p;
  };
  YarnParams mat = yarn();
  mat.E0_crush = 0;
  MesoModel model(mesh, {mat},
                  Hex8Settings{HexIntegration::uniform_strain, YarnFrame::fibre, hourglass_modulus},
                  false, prescribe);
  const int np = model.num_user_prescribed();
  auto path = [&](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(np);
    for (int k = 0; k < 2 * 7; ++k) v[2 * k + 1] = 0.03 * lambda;  // x = 3 mm face, 1 %
    v[np - 1] = -0.05 * lambda;
    return v;
  };
  NewtonOptions opt;
  opt.increments = 2;
  opt.max_cutbacks = 2;
  opt.max_iterations = 12;
  opt.solver = LinearSolverKind::umfpack;
  PointLoadResult out;
  try {
    solve_newton(model, path, opt);
    out.converged = true;
  } catch (const NumericalError& e) {
    out.error = e.what();
    return out;
  }
  const Eigen::VectorXd u = model.displacements();
  // Checkerboard amplitude: sum of (-1)^(i+j) u_z over the top nodes, per node.
  double cb = 0;
  for (int j = 0; j <= 6; ++j)
    for (int i = 0; i <= 6; ++i) cb += ((i + j) % 2 ? -1 : 1) * u[3 * block_node(spec, i, j, 1) + 2];
  out.checkerboard = std::abs(cb) / 49.0 / 0.05;
  out.hg_ratio = model.hourglass_energy() / model.internal_energy();
  return out;
}
}  // namespace

TEST(Hourglass, PointLoadStaysStableWithSmallHourglassEnergy) {
  const PointLoadResult with = point_load(-1.0);  // default 1e-3 E1
  std::printf("[hourglass E_hg = 1e-3 E1] converged %d, E_hg / E_int = %.3f %%, checkerboard "
              "amplitude / depth = %.2e\n", with.converged, 100 * with.hg_ratio, with.checkerboard);
  const PointLoadResult weak = point_load(5.0);  // scaled on the yarn shear modulus
  std::printf("[hourglass E_hg = G12] converged %d, E_hg / E_int = %.3f %%, checkerboard "
              "amplitude / depth = %.2e %s\n", weak.converged, 100 * weak.hg_ratio,
              weak.checkerboard, weak.error.c_str());
  const PointLoadResult none = point_load(0.0);
  std::printf("[hourglass none] converged %d, checkerboard %.2e %s\n", none.converged,
              none.checkerboard, none.error.substr(0, 160).c_str());
  ASSERT_TRUE(with.converged) << with.error;
  EXPECT_LT(with.hg_ratio, 0.05);
  EXPECT_GT(with.hg_ratio, 0.0);
  EXPECT_LT(with.checkerboard, 0.05);
  // Without stabilization the point load finds the zero-energy modes.
  EXPECT_TRUE(!none.converged || none.checkerboard > 10 * with.checkerboard);
}

TEST(NewtonFailure, NonConvergenceKeepsTheLastConvergedState) {
  BlockSpec spec;
  const HexMesh mesh = make_structured_block(spec);
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (int n = 0; n < 8; ++n)
      for (int i = 0; i < 3; ++i) p.push_back(d.node_dof(n, i));
    return p;
  };
  MesoModel model(mesh, {yarn()}, Hex8Settings{}, false, prescribe);
  // Squash the element through itself: it inverts at 1/1.2 of the path.
  auto path = [](double lambda) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(24);
    for (int n : {4, 5, 6, 7}) v[3 * n + 2] = -1.2 * lambda;
    return v;
  };
  NewtonOptions opt;
  opt.max_cutbacks = 5;
  try {
    solve_newton(model, path, opt);
    FAIL() << "expected NoConvergence";
  } catch (const NoConvergence& e) {
    std::printf("[non-convergence] %s\n", e.what());
    EXPECT_GT(e.last_converged_load_factor, 0.75);
    EXPECT_LT(e.last_converged_load_factor, 1.0 / 1.2);
    // The model holds the last converged state.
    const Eigen::VectorXd u = model.displacements();
    EXPECT_NEAR(u[3 * 6 + 2], -1.2 * e.last_converged_load_factor, 1e-12);
    EXPECT_NE(std::string(e.what()).find("increment"), std::string::npos);
    EXPECT_EQ(meso_exit_code(e), 3);
  }
}

TEST(NewtonFailure, BadInputIsAnInputError) {
  BlockSpec spec;
  const HexMesh mesh = make_structured_block(spec);
  YarnParams bad = yarn();
  bad.E1 = -1;
  try {
    MesoModel model(mesh, {bad}, Hex8Settings{}, false, std::vector<int>{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("E1"), std::string::npos);
    EXPECT_EQ(meso_exit_code(e), 2);
  }
  MesoModel model(mesh, {yarn()}, Hex8Settings{}, false, std::vector<int>{0, 1});
  auto wrong = [](double) { return Eigen::VectorXd::Zero(5).eval(); };
  EXPECT_THROW(solve_newton(model, wrong, NewtonOptions{}), InputError);
  EXPECT_THROW(make_structured_block(BlockSpec{{1, 1, 1}, 0, 1, 1}), InputError);
  EXPECT_THROW(hex_integration_from_string("reduced"), InputError);
}
