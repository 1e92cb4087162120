// Explicit quasi-static route against Newton on the same periodic problem (no contact): a
// distorted 3x3x2 block, biaxial k = 0.5 to 2 % and picture-frame shear to 0.3 rad. The
// explicit end state must give the Newton reactions, the work of the drivers must equal the
// stored energy plus the damping work plus the kinetic energy, and the damping and kinetic
// shares must be small (the run is quasi-static).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/errors.hpp"
#include "meso/mesh/structured_block.hpp"
#include "tests/meso/periodic_block_fixture.hpp"
#include "meso/solver/macro_loads.hpp"
#include "meso/solver/quasistatic_solver.hpp"

using namespace wovenform;
using namespace wovenform::meso;

using test::distorted_periodic_block;
namespace {
YarnParams yarn() { return test::block_yarn(); }
}  // namespace

class QuasiStaticVsNewton : public ::testing::TestWithParam<int> {};

TEST_P(QuasiStaticVsNewton, SameEndStateAndEnergyBalance) {
  const int path = GetParam();
  BlockSpec spec;
  const HexMesh mesh = distorted_periodic_block(spec);
  const int pinned = block_node(spec, 1, 1, 1);
  auto H = [&](double l) { return path == 0 ? biaxial_H(0.02 * l, 0.5) : shear_H(0.3 * l); };
  auto make = [&] {
    return MesoModel(mesh, {yarn()}, Hex8Settings{}, true,
                     [&](const DofMap& d) { return macro_prescribed(d, pinned); });
  };
  MesoModel implicit = make();
  NewtonOptions nopt;
  nopt.increments = 20;
  solve_newton(implicit, macro_path(H), nopt);
  const MacroH R_newton = driver_reactions(implicit);

  MesoModel model = make();
  QuasiStaticOptions opt;
  opt.steps = 4000;
  int records = 0;
  QuasiStaticRecord last;
  const QuasiStaticReport rep =
      solve_quasistatic(model, macro_path(H), opt, [&](const QuasiStaticRecord& r) {
        ++records;
        last = r;
      });
  const MacroH R = driver_reactions(model);
  const double diff = (R - R_newton).norm() / R_newton.norm();
  const double stored = model.internal_energy();
  const double balance =
      std::abs(rep.driver_work + rep.affine_work - stored - rep.damping_work - rep.kinetic) /
      rep.driver_work;
  std::printf("[%s] |R - R_newton|/|R_newton| = %.3e, W = %.5e mJ, stored %.5e, damping %.3e, "
              "affine %.3e, kinetic %.3e, balance %.2e, hold change %.2e, KE/IE max %.2e, %d steps %.2f s\n",
              path == 0 ? "biaxial k=0.5" : "shear 0.3 rad", diff, rep.driver_work, stored,
              rep.damping_work, rep.affine_work, rep.kinetic, balance, rep.hold_change,
              rep.kinetic_to_internal_max, rep.steps, rep.wall_s);
  EXPECT_EQ(records, opt.records + 1);  // the ramp records and the state after the hold
  EXPECT_TRUE(last.hold);
  EXPECT_LT(diff, 5e-3);
  EXPECT_LT(balance, 1e-3);
  EXPECT_LT(rep.damping_work, 0.02 * rep.driver_work);
  EXPECT_LT(rep.kinetic_to_internal_max, 0.01);
  EXPECT_LT(rep.hold_change, 5e-3);
}

INSTANTIATE_TEST_SUITE_P(Paths, QuasiStaticVsNewton, ::testing::Values(0, 1));

TEST(QuasiStatic, RejectsAnUnstableSafetyFactor) {
  BlockSpec spec;
  const HexMesh mesh = distorted_periodic_block(spec);
  MesoModel model(mesh, {yarn()}, Hex8Settings{}, true,
                  [&](const DofMap& d) { return macro_prescribed(d, 0); });
  QuasiStaticOptions opt;
  opt.step_safety = 1.2;
  EXPECT_THROW(solve_quasistatic(model, macro_path([](double l) { return biaxial_H(0.01 * l, 1); }),
                                 opt, {}),
               common::InputError);
}
