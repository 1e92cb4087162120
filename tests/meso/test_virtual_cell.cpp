// Virtual tests on a real unit cell (coarse plain glass weave, data/weaves/plain_glass.json):
// the contact state at rest (pair counts, the pre-load that the stress-free start removes, the
// cost of one assembly: elements vs contact), and that a small frictionless equibiaxial
// increment converges with the yarns in tension. With the weave's friction 0.2 Newton does NOT
// yet converge on this cell (residual cycling at ~2e-2 N, see the commit message), so the
// converging test is frictionless on purpose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>

#include "common/config.hpp"
#include "common/stopwatch.hpp"
#include "common/work_sharing.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/solver/macro_loads.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

using namespace wovenform;
using namespace wovenform::meso;

namespace {
std::string weave_path() {
  return std::string(WOVENFORM_TEST_DATA) + "/../../data/weaves/plain_glass.json";
}

struct Cell {
  CellResult cell;
  VirtualTestSpec spec;
};
const Cell& coarse_cell() {
  static const Cell c = [] {
    const auto doc =
        common::load_validated(weave_path(), common::schema_dir() + "/weave.schema.json");
    Cell r{mesh_cell(with_density(weave_from_json(doc, weave_path()), "coarse"), weave_path()),
           virtual_tests_from_json(doc, weave_path())};
    return r;
  }();
  return c;
}
}  // namespace

TEST(VirtualCell, ContactAtRestAndAssemblyCost) {
  const Cell& c = coarse_cell();
  const HexMesh& mesh = c.cell.mesh;
  std::printf("coarse cell: %zu nodes, %zu hexes, min gap %.4g mm (%s)\n", mesh.nodes.size(),
              mesh.hexes.size(), c.cell.checks.min_gap_mm, c.cell.checks.min_gap_where.c_str());
  MesoModel model(mesh, {c.spec.material}, c.spec.hex, true,
                  [](const DofMap& d) {
                    int n = 0;
                    while (d.is_dependent(n)) ++n;
                    return macro_prescribed(d, n);
                  });
  Assembly a;
  auto t0 = common::Clock::now();
  model.evaluate(model.q(), 0.0, true, a);
  const double t_el = common::seconds_since(t0);
  const int nnz_el = static_cast<int>(a.K.nonZeros());
  // Without the stress-free start, for comparison: the ramp pre-loads the crossovers.
  double preload_N = 0, rest_residual_N = 0;
  {
    MesoModel m0(mesh, {c.spec.material}, c.spec.hex, true, [](const DofMap& d) {
      int n = 0;
      while (d.is_dependent(n)) ++n;
      return macro_prescribed(d, n);
    });
    ContactSettings cs = c.spec.contact;
    cs.stress_free_start = false;
    auto k0 = std::make_shared<YarnContact>(mesh, cs);
    m0.add_form(k0);
    Assembly a0;
    m0.evaluate(m0.q(), 0.0, false, a0);
    k0->commit();
    preload_N = k0->report().normal_force_N;
    rest_residual_N = a0.residual.norm();
    std::printf("without stress-free start: normal force at rest %.4g N, |r| at rest %.4g N\n",
                preload_N, rest_residual_N);
  }
  auto contact = std::make_shared<YarnContact>(mesh, c.spec.contact);
  t0 = common::Clock::now();
  model.add_form(contact);
  const double t_add = common::seconds_since(t0);
  t0 = common::Clock::now();
  model.evaluate(model.q(), 0.0, true, a);
  const double t_all = common::seconds_since(t0);
  contact->commit();
  const ContactReport& r = contact->report();
  std::printf(
      "slaves %d, candidates %d, active at rest %d, normal force at rest %.4g N, "
      "stored %.4g mJ, |r| at rest %.4g N, adjusted %d (max offset %.3g mm)\n",
      contact->num_slave_nodes(), r.candidates, r.active, r.normal_force_N, r.stored_energy_mJ,
      a.residual.norm(), r.adjusted, r.max_offset_mm);
  std::printf("assembly: elements %.3f s (nnz %d), with contact %.3f s (nnz %d), add_form %.3f s\n",
              t_el, nnz_el, t_all, static_cast<int>(a.K.nonZeros()), t_add);
  EXPECT_GT(r.candidates, 0);
  EXPECT_GT(r.active, 0);  // the crossovers are engaged at rest (no free yarns)
  EXPECT_EQ(r.adjusted, r.active);
  EXPECT_LT(r.normal_force_N, 0.05 * preload_N);
  EXPECT_LT(a.residual.norm(), 0.05 * rest_residual_N);
}

TEST(VirtualCell, SmallFrictionlessEquibiaxialIncrementConverges) {
  const Cell& c = coarse_cell();
  VirtualTestSpec spec = c.spec;
  spec.method = VirtualTestMethod::newton;
  spec.contact.friction = 0;
  // The contact this test was written for (Newton's convergence with the contact tangent): the
  // stiff penalty and short ramp that were the defaults before the explicit route.
  spec.contact.penalty_N_mm3 = 1e4;
  spec.contact.ramp_mm = 0.02;
  // and the one-point hexahedra it was written on: with the 2x2x2 points (the default) this
  // increment's residual stalls at 4.2e-6 N after quadratic convergence to 1.7e-5 N (the
  // explicit route is the default; Newton's stall there is not understood yet)
  spec.hex.integration = HexIntegration::uniform_strain;
  spec.max_strain = 0.001;
  spec.increments_biaxial = 2;
  spec.newton.max_cutbacks = 0;
  const auto t0 = common::Clock::now();
  const LoadCaseResult r = run_biaxial(c.cell.mesh, spec, 1.0, [](const std::string& n,
                                                                   const IncrementReport& ir) {
    std::printf("  %s inc %d load %.3f it %d conv %d asm %.2f fac %.2f res:", n.c_str(),
                ir.increment, ir.load_factor, ir.iterations, ir.converged ? 1 : 0, ir.assembly_s,
                ir.factorization_s);
    for (double x : ir.residual_norms) std::printf(" %.2e", x);
    std::printf("\n");
  });
  std::printf("k=1 to %.3g: ok %d reached %.3f, %d increments, %d iterations, T11 %.4g N, T22 "
              "%.4g N, penetration %.3g mm, balance %.3g, %.1f s\n",
              spec.max_strain, r.ok ? 1 : 0, r.reached, r.increments, r.newton_iterations,
              r.t11_N.back(), r.t22_N.back(), r.max_penetration_mm, r.energy_balance_error(),
              common::seconds_since(t0));
  ASSERT_TRUE(r.ok) << r.diagnosis;
  EXPECT_GT(r.t11_N.back(), 0.0);
  EXPECT_GT(r.t22_N.back(), 0.0);
}


// A case whose explicit steps are shared with a serving thread (run_virtual_tests lends the
// threads that have no case left) computes the same numbers, bit for bit, as on its own thread:
// the element and contact loops are cut into fixed parts summed in order. Shear with friction:
// contact active, sliding, the elements' stiffness bound refreshed (mass update) on the way.
TEST(VirtualCell, SharedStepsGiveTheSameCurveBitForBit) {
  const Cell& c = coarse_cell();
  VirtualTestSpec spec = c.spec;
  spec.shear_max_rad = 30 * M_PI / 180;
  spec.explicit_shear.steps = 1200;
  spec.explicit_shear.records = 6;
  spec.explicit_shear.mass_update_interval = 300;
  spec.explicit_shear.stop_when_dynamic = false;
  spec.explicit_shear.adaptive_rate = false;  // a short fixed ramp: what is shared, not its rate
  spec.explicit_biaxial.steps = 1000;         // the settling step's ramp
  // A ramp this short jolts the crossovers: the one-point hexahedra ride it, the 2x2x2 points
  // (the default) run away at 3 deg. What is tested is the sharing, on the cheaper element.
  spec.hex.integration = HexIntegration::uniform_strain;
  const LoadCaseResult alone = run_shear(c.cell.mesh, spec);
  common::WorkSharing sharing;
  std::thread server([&] { sharing.serve(); });
  while (sharing.serving() == 0) std::this_thread::yield();
  const LoadCaseResult shared = run_shear(c.cell.mesh, spec, {}, &sharing);
  sharing.stop();
  server.join();
  std::printf("parts run by the server: %ld\n", sharing.parts_served());
  EXPECT_GT(sharing.parts_served(), 1000);
  ASSERT_TRUE(alone.ok) << alone.diagnosis;
  ASSERT_TRUE(shared.ok) << shared.diagnosis;
  ASSERT_EQ(alone.couple_Nmm.size(), shared.couple_Nmm.size());
  std::printf("shear to 30 deg: couple %.6g N mm, contact active %d, internal %.6g mJ\n",
              alone.couple_Nmm.back(), alone.contact_active, alone.internal_energy_mJ);
  EXPECT_GT(alone.contact_active, 0);
  for (size_t i = 0; i < alone.couple_Nmm.size(); ++i)
    EXPECT_EQ(alone.couple_Nmm[i], shared.couple_Nmm[i]) << "record " << i;
  EXPECT_EQ(alone.internal_energy_mJ, shared.internal_energy_mJ);
  EXPECT_EQ(alone.friction_dissipation_mJ, shared.friction_dissipation_mJ);
}
