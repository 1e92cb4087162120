// Biaxial virtual tests on the coarse plain glass cell (data/weaves/plain_glass.json) by the
// explicit quasi-static route, with the weave's friction 0.2: the properties the tables must
// have whatever the numbers (issue 5): a balanced fabric gives T11(a, b) = T22(b, a), the
// equibiaxial response stiffens from a soft start towards straight yarns (never beyond), the uniaxial one is
// softer at small strain, the drivers' work equals the stored energy plus friction, and each
// ray ends close to equilibrium (the hold at the end load). Rays k = 0, 0.5, 1, 2, inf to 1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <atomic>
#include <map>
#include <thread>

#include "common/config.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/geometry/yarn_geometry.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

using namespace wovenform;
using namespace wovenform::meso;

namespace {
struct Rays {
  CellResult cell;
  VirtualTestSpec spec;
  std::map<double, LoadCaseResult> by_k;
};

const Rays& rays() {
  static const Rays r = [] {
    const std::string path =
        std::string(WOVENFORM_TEST_DATA) + "/../../data/weaves/plain_glass.json";
    const auto doc = common::load_validated(path, common::schema_dir() + "/weave.schema.json");
    Rays out{mesh_cell(with_density(weave_from_json(doc, path), "coarse"), path),
             virtual_tests_from_json(doc, path), {}};
    out.spec.max_strain = 0.01;
    out.spec.k_values = {0, 0.5, 1, 2, std::numeric_limits<double>::infinity()};
    const int nk = static_cast<int>(out.spec.k_values.size());
    std::vector<LoadCaseResult> res(nk);
    std::atomic<int> next{0};
    auto worker = [&] {
      for (int i; (i = next++) < nk;) res[i] = run_biaxial(out.cell.mesh, out.spec, out.spec.k_values[i]);
    };
    std::thread t1(worker), t2(worker);
    t1.join();
    t2.join();
    for (int i = 0; i < nk; ++i) {
      const LoadCaseResult& c = res[i];
      std::printf("%-13s ok %d  T11 %8.3f N  T22 %8.3f N  balance %.4f  damping %.4f mJ of %.4f  "
                  "hold %.2e  KE/IE %.3f  hg/int %.4f  pen %.2e mm  %.1f s\n",
                  c.name.c_str(), c.ok ? 1 : 0, c.t11_N.back(), c.t22_N.back(),
                  c.energy_balance_error(), c.damping_work_mJ, c.driver_work_mJ, c.hold_change,
                  c.kinetic_to_internal_max, c.hourglass_energy_mJ / c.internal_energy_mJ,
                  c.max_penetration_mm, c.wall_s);
      for (size_t j = 0; j < c.eps11.size(); ++j)
        std::printf("    eps %.5f %.5f  T %9.4f %9.4f\n", c.eps11[j], c.eps22[j], c.t11_N[j],
                    c.t22_N[j]);
      out.by_k[out.spec.k_values[i]] = c;
    }
    return out;
  }();
  return r;
}
const LoadCaseResult& ray(double k) { return rays().by_k.at(k); }
constexpr double inf = std::numeric_limits<double>::infinity();
}  // namespace

namespace {
void EveryRayCompletesNearEquilibrium() {
  for (const auto& [k, c] : rays().by_k) {
    ASSERT_TRUE(c.ok) << c.name << ": " << c.diagnosis;
    EXPECT_EQ(c.eps11.size(), static_cast<size_t>(rays().spec.increments_biaxial + 1)) << c.name;
    EXPECT_LT(c.hold_change, 0.02) << c.name;  // the reactions move < 2 % in the hold
    EXPECT_GT(c.internal_energy_mJ, 0.0) << c.name;
    EXPECT_LT(c.hourglass_energy_mJ, 0.05 * c.internal_energy_mJ) << c.name;
  }
}

void WorkOfTheDriversIsStoredOrDissipatedByFriction() {
  for (const auto& [k, c] : rays().by_k) {
    ASSERT_TRUE(c.ok) << c.name;
    EXPECT_LT(c.energy_balance_error(), 0.02) << c.name << ": damping " << c.damping_work_mJ
                                              << " mJ of " << c.driver_work_mJ << " mJ";
  }
}

/// T11 along the ray k at the recorded point i against T22 along the ray 1/k at the same point
/// (the strains are swapped): warp and weft are the same yarn in the plain weave.
void BalancedFabricIsSymmetric() {
  for (const auto& [k, kk] : {std::pair{0.0, inf}, std::pair{0.5, 2.0}, std::pair{1.0, 1.0}}) {
    const LoadCaseResult &a = ray(k), &b = ray(kk);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_EQ(a.eps11.size(), b.eps11.size());
    for (size_t i = a.eps11.size() / 3; i < a.eps11.size(); ++i) {
      ASSERT_NEAR(a.eps11[i], b.eps22[i], 1e-12);
      const double t1 = a.t11_N[i], t2 = b.t22_N[i];
      EXPECT_LT(std::abs(t1 - t2), 0.02 * std::max(std::abs(t1), std::abs(t2)))
          << a.name << " T11 " << t1 << " vs " << b.name << " T22 " << t2 << " at point " << i;
    }
  }
}

/// Equibiaxial: the tangent stiffens from a soft start (the crossovers crush, the undulation
/// straightens) towards that of straight yarns, E1 times the section's area, and never beyond it.
/// (With the modes law of the shipped cell the ray is still stiffening at 1 %: measured slopes
/// 0.28 / 0.41 / 0.48 E1 A over the last three intervals.)
void EquibiaxialStiffensTowardsTheStraightYarns() {
  const LoadCaseResult& c = ray(1.0);
  ASSERT_TRUE(c.ok);
  const size_t n = c.eps11.size();
  ASSERT_GE(n, 7u);
  auto slope = [&](size_t i) {  // tangent over the interval [i-1, i] [N per yarn]
    return (c.t11_N[i] - c.t11_N[i - 1]) / (c.eps11[i] - c.eps11[i - 1]);
  };
  const std::string path =
      std::string(WOVENFORM_TEST_DATA) + "/../../data/weaves/plain_glass.json";
  const auto doc = common::load_validated(path, common::schema_dir() + "/weave.schema.json");
  const WeaveSpec w = weave_from_json(doc, path);
  const double straight = rays().spec.material.E1 * section_area(w.warp);
  std::printf("equibiaxial tangents / (E1 A = %.0f N):", straight);
  for (size_t i = 1; i < n; ++i) std::printf(" %.3f", slope(i) / straight);
  std::printf("\n");
  EXPECT_LT(slope(1), 0.6 * slope(n - 1));  // non-linear at small strain
  for (size_t i = 2; i < n; ++i) {
    EXPECT_GT(slope(i), 0.95 * slope(i - 1)) << "interval " << i;  // stiffening
    EXPECT_LT(slope(i), 1.02 * straight) << "interval " << i;      // at most straight yarns
  }
}

void UniaxialIsSofterThanEquibiaxialAtSmallStrain() {
  const LoadCaseResult &u = ray(0.0), &e = ray(1.0);
  ASSERT_TRUE(u.ok && e.ok);
  for (size_t i = 1; i <= 2; ++i) {
    ASSERT_NEAR(u.eps11[i], e.eps11[i], 1e-12);
    EXPECT_LT(u.t11_N[i], e.t11_N[i]) << "at eps11 = " << u.eps11[i];
  }
}
}  // namespace

// One test (one process): ctest runs every TEST in a process of its own and the rays take
// about two minutes.
TEST(VirtualTables, BiaxialRaysOfTheCoarsePlainCell) {
  {
    SCOPED_TRACE("EveryRayCompletesNearEquilibrium");
    EveryRayCompletesNearEquilibrium();
  }
  {
    SCOPED_TRACE("WorkOfTheDriversIsStoredOrDissipatedByFriction");
    WorkOfTheDriversIsStoredOrDissipatedByFriction();
  }
  {
    SCOPED_TRACE("BalancedFabricIsSymmetric");
    BalancedFabricIsSymmetric();
  }
  {
    SCOPED_TRACE("EquibiaxialStiffensTowardsTheStraightYarns");
    EquibiaxialStiffensTowardsTheStraightYarns();
  }
  {
    SCOPED_TRACE("UniaxialIsSofterThanEquibiaxialAtSmallStrain");
    UniaxialIsSofterThanEquibiaxialAtSmallStrain();
  }
}

/// A finer cell than the file's gets proportionally more explicit steps; a coarser one keeps them.
TEST(VirtualTables, ExplicitStepsFollowTheElementsBetweenCrossovers) {
  VirtualTestSpec spec;
  spec.explicit_biaxial.steps = 8000;
  spec.explicit_shear.steps = 12000;
  EXPECT_DOUBLE_EQ(explicit_steps_factor(12, 18), 1.5);
  scale_explicit_steps(spec, explicit_steps_factor(12, 18));
  EXPECT_EQ(spec.explicit_biaxial.steps, 12000);
  EXPECT_EQ(spec.explicit_shear.steps, 18000);
  EXPECT_DOUBLE_EQ(explicit_steps_factor(12, 6), 1.0);
  scale_explicit_steps(spec, explicit_steps_factor(12, 6));
  EXPECT_EQ(spec.explicit_shear.steps, 18000);
}
