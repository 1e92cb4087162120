// MesoModel::update_stiffened_rows: elements whose section stiffened since their stiffness bound
// was taken get a new tangent, and the bound vector becomes the one a full refresh gives; the
// others keep theirs. A 2x1x1 block of the modes law (compaction exponent 10), one element
// compacted across the fibre by 20 %, the other left at rest.
#include <gtest/gtest.h>

#include <cmath>

#include "meso/mesh/structured_block.hpp"
#include "meso/solver/newton_solver.hpp"

using namespace wovenform::meso;

namespace {
YarnParams compacting_yarn() {
  YarnParams p;
  p.transverse = TransverseLaw::modes;
  p.E1 = 1;  // soft fibres: the section's modulus shows in the bound
  p.E_eps = 0;
  p.E0_crush = 0;
  p.K_comp = 0.1;
  p.comp_exponent = 10;
  p.G12 = p.G13 = p.G23 = 0.1;
  return p;
}
}  // namespace

TEST(StiffenedRows, ACompactedElementGetsTheBoundOfAFullRefreshTheOtherKeepsItsOwn) {
  BlockSpec spec;
  spec.nx = 2;
  spec.size = {2, 1, 1};
  const HexMesh mesh = make_structured_block(spec);
  // z fixed on the bottom; the top of the first element (i = 0, 1) pressed down, the rest free.
  auto prescribe = [&](const DofMap& d) {
    std::vector<int> p;
    for (int i = 0; i <= 2; ++i)
      for (int j = 0; j <= 1; ++j) p.push_back(d.node_dof(block_node(spec, i, j, 0), 2));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 0), 0));
    p.push_back(d.node_dof(block_node(spec, 0, 0, 0), 1));
    p.push_back(d.node_dof(block_node(spec, 2, 0, 0), 1));
    for (int j = 0; j <= 1; ++j) p.push_back(d.node_dof(block_node(spec, 0, j, 1), 2));
    return p;
  };
  for (const HexIntegration integration : {HexIntegration::full, HexIntegration::uniform_strain}) {
    SCOPED_TRACE(to_string(integration));
    MesoModel model(mesh, {compacting_yarn()}, Hex8Settings{integration, YarnFrame::fibre, 1.0},
                    false, prescribe);
    Eigen::VectorXd rows = model.element_row_bound();
    const Eigen::VectorXd at_rest = rows;
    auto path = [&](double lambda) {  // in the order of prescribe: the pressed nodes last
      Eigen::VectorXd v = Eigen::VectorXd::Zero(model.num_user_prescribed());
      v.tail<2>().setConstant(-0.2 * lambda);
      return v;
    };
    NewtonOptions opt;
    solve_newton(model, path, opt);
    // Nothing to renew below the growth the section reached (about exp(10 * 0.1) at the pressed
    // nodes), one element renewed below it, and then the full refresh's bound.
    EXPECT_EQ(model.update_stiffened_rows(rows, 1e6), 0);
    EXPECT_EQ(rows, at_rest);
    EXPECT_EQ(model.update_stiffened_rows(rows, 1.25), 1);
    const Eigen::VectorXd refreshed = model.element_row_bound();
    // Nodes of the compacted element alone (i = 0) have the full refresh's rows; nodes of the
    // other alone (i = 2), which deformed a little but stiffened less, keep the rows at rest.
    const double tol = 1e-12 * refreshed.cwiseAbs().maxCoeff();
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= 1; ++k)
        for (int d = 0; d < 3; ++d) {
          const int i0 = 3 * block_node(spec, 0, j, k) + d, i2 = 3 * block_node(spec, 2, j, k) + d;
          EXPECT_NEAR(rows[i0], refreshed[i0], tol) << "node (0," << j << "," << k << ") dof " << d;
          EXPECT_EQ(rows[i2], at_rest[i2]) << "node (2," << j << "," << k << ") dof " << d;
        }
    const int pressed_z = 3 * block_node(spec, 0, 0, 1) + 2;
    EXPECT_GT(rows[pressed_z], 1.1 * at_rest[pressed_z]);
    EXPECT_NE(refreshed[3 * block_node(spec, 2, 0, 1) + 2], at_rest[3 * block_node(spec, 2, 0, 1) + 2]);
    EXPECT_EQ(model.update_stiffened_rows(rows, 1.25), 0);  // taken: nothing grew since
  }
}
