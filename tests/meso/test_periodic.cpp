// Periodic conditions: the constraint map, a homogeneous block under a periodic macro
// deformation (homogeneous stress, free top and bottom faces, reactions = V0 * first
// Piola-Kirchhoff stress) and the two load paths with their power balance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "meso/mesh/structured_block.hpp"
#include "tests/meso/periodic_block_fixture.hpp"
#include "meso/solver/macro_loads.hpp"

using namespace wovenform::meso;

using test::distorted_periodic_block;
namespace {
YarnParams yarn() { return test::block_yarn(); }
}  // namespace

TEST(PeriodicDofMap, ExpandsToTheMacroJumpOnEveryPair) {
  BlockSpec spec;
  const HexMesh mesh = distorted_periodic_block(spec);
  const DofMap dofs(mesh, true);
  Eigen::VectorXd q = Eigen::VectorXd::Random(dofs.num_reduced());
  MacroH H;
  H << 0.1, -0.2, 0.05, 0.3, 0.02, -0.04;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) q[dofs.driver(i, j)] = H(i, j);
  const Eigen::VectorXd u = dofs.expand(q);
  double err = 0;
  for (const PeriodicPair& p : mesh.periodic) {
    const Eigen::Vector3d L(p.shift_x * mesh.cell_x_mm, p.shift_y * mesh.cell_y_mm, 0);
    err = std::max(err, (u.segment<3>(3 * p.node) - u.segment<3>(3 * p.image) - H * L.head<2>())
                            .norm());
  }
  EXPECT_LT(err, 1e-14);
  EXPECT_EQ(dofs.num_reduced(), 3 * 3 * 3 * 3 + 6);  // 3x3 independent columns, 3 layers of nodes
  HexMesh bad = mesh;
  bad.periodic[0].image = bad.periodic[1].node == bad.periodic[0].image ? 0 : 1;
  EXPECT_THROW(DofMap(bad, true), wovenform::common::InputError);
}

class PeriodicBlock : public ::testing::TestWithParam<HexIntegration> {};

TEST_P(PeriodicBlock, HomogeneousBlockGivesHomogeneousStress) {
  BlockSpec spec;
  const HexMesh mesh = distorted_periodic_block(spec);
  const int pinned = block_node(spec, 1, 1, 1);
  MesoModel model(mesh, {yarn()}, Hex8Settings{GetParam(), YarnFrame::fibre, -1.0}, true,
                  [&](const DofMap& d) { return macro_prescribed(d, pinned); });
  MacroH H;
  H << 0.03, 0.06, 0.08, -0.01, 0.0, 0.0;  // stretch, in-plane shear and rotation
  NewtonOptions opt;
  opt.increments = 5;
  opt.tol_residual = 1e-12;
  opt.solver = LinearSolverKind::umfpack;
  solve_newton(model, macro_path([&](double l) { return MacroH(l * H); }), opt);
  const Eigen::Matrix3d s0 = model.stresses()[0];
  double spread = 0;
  for (const Eigen::Matrix3d& s : model.stresses()) spread = std::max(spread, (s - s0).norm());
  // Free top and bottom faces: sigma . e3 = 0 in the (homogeneous) current configuration.
  const double free_face = s0.col(2).norm();
  // Reactions are the power conjugates of H: R = V0 P (first Piola-Kirchhoff), in-plane columns.
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F.leftCols<2>() += H;
  const Eigen::VectorXd u = model.displacements();
  const int top = block_node(spec, 0, 0, 2), bottom = block_node(spec, 0, 0, 0);
  F.col(2) = (mesh.nodes[top] + u.segment<3>(3 * top) - mesh.nodes[bottom] -
              u.segment<3>(3 * bottom)) / spec.size.z();
  const Eigen::Matrix3d P = F.determinant() * s0 * F.inverse().transpose();
  const double V0 = spec.size.prod();
  const MacroH R = driver_reactions(model);
  const double err_R = (R - V0 * P.leftCols<2>()).norm() / (V0 * P.norm());
  std::printf("[periodic %s] stress spread %.2e of %.3e MPa, |sigma e3| = %.2e MPa, "
              "|R - V0 P| / |V0 P| = %.2e, T11 = %.4f N/yarn\n",
              to_string(GetParam()).c_str(), spread, s0.norm(), free_face, err_R,
              warp_tension_per_yarn(mesh, R));
  EXPECT_LT(spread, 1e-8 * s0.norm());
  EXPECT_LT(free_face, 1e-8 * s0.norm());
  EXPECT_LT(err_R, 1e-8);
  EXPECT_GT(s0(0, 0), 10.0);  // really loaded
}

INSTANTIATE_TEST_SUITE_P(Options, PeriodicBlock,
                         ::testing::Values(HexIntegration::uniform_strain, HexIntegration::full));

/// Biaxial tension with k = 0.5 and picture-frame shear: the work of the driver reactions
/// (trapezoidal rule over the increments) equals the internal energy.
TEST(PeriodicLoadPaths, BiaxialAndShearObeyThePowerBalance) {
  BlockSpec spec;
  const HexMesh mesh = distorted_periodic_block(spec);
  const int pinned = block_node(spec, 1, 1, 1);
  for (int path = 0; path < 2; ++path) {
    MesoModel model(mesh, {yarn()}, Hex8Settings{}, true,
                    [&](const DofMap& d) { return macro_prescribed(d, pinned); });
    auto H = [&](double l) { return path == 0 ? biaxial_H(0.02 * l, 0.5) : shear_H(0.3 * l); };
    NewtonOptions opt;
    opt.increments = 20;
    MacroH R_prev = MacroH::Zero(), H_prev = MacroH::Zero();
    double work = 0, couple = 0;
    std::vector<IncrementReport> reps = solve_newton(
        model, macro_path(H), opt, [&](const IncrementReport& r) {
          if (!r.converged) return;
          const MacroH R = driver_reactions(model), Hn = H(r.load_factor);
          work += 0.5 * (R + R_prev).cwiseProduct(Hn - H_prev).sum();
          R_prev = R;
          H_prev = Hn;
          if (path == 1) couple = shear_couple(R, 0.3 * r.load_factor);
        });
    const double balance = std::abs(work - model.internal_energy()) / model.internal_energy();
    const MacroH R = driver_reactions(model);
    if (path == 0)
      std::printf("[biaxial k=0.5 eps11=2%%] T11 = %.4f N/yarn, T22 = %.4f N/yarn, W_ext = %.5e mJ,"
                  " W_int = %.5e mJ, balance %.2e, E_hg/E_int = %.2e\n",
                  warp_tension_per_yarn(mesh, R), weft_tension_per_yarn(mesh, R), work,
                  model.internal_energy(), balance,
                  model.hourglass_energy() / model.internal_energy());
    else
      std::printf("[shear gamma=0.3] C = %.5e N mm per cell, W_ext = %.5e mJ, W_int = %.5e mJ, "
                  "balance %.2e\n", couple, work, model.internal_energy(), balance);
    EXPECT_LT(balance, 2e-3);
    EXPECT_GT(model.internal_energy(), 0.0);
    if (path == 0) {
      EXPECT_GT(warp_tension_per_yarn(mesh, R), 0.0);
    } else {
      EXPECT_GT(couple, 0.0);
    }
  }
}
