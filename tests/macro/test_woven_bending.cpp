// The rotation-free bending hinges (macro/elements/woven_bending.hpp): internal forces are the exact
// gradient of the energy, rigid motion and in-plane motion bend nothing, and a strip bent to a
// circular arc gives back the input moment-curvature law.
#include "macro/elements/woven_bending.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "common/errors.hpp"
#include "macro/mesh/blank_mesh.hpp"

using namespace wovenform::macro;

namespace {
std::vector<BendingHinge> hinges_of(const FabricMesh& m, const std::vector<char>& rigid = {}) {
  return make_bending_hinges(m, rigid);
}

double total_energy(const std::vector<BendingHinge>& hs, const BendingLaw& law, const std::vector<Vec3>& x) {
  double e = 0;
  for (const auto& h : hs) e += hinge_energy(h, law, x.data());
  return e;
}

std::vector<Vec3> total_forces(const std::vector<BendingHinge>& hs, const BendingLaw& law, const std::vector<Vec3>& x) {
  std::vector<Vec3> f(x.size(), {0, 0, 0});
  for (const auto& h : hs) {
    Vec3 fh[6];
    hinge_forces(h, law, x.data(), fh);
    const int nodes[6] = {h.a, h.b, h.n[0], h.n[1], h.n[2], h.n[3]};
    for (int k = 0; k < 6; ++k) f[static_cast<std::size_t>(nodes[k])] = f[static_cast<std::size_t>(nodes[k])] + fh[k];
  }
  return f;
}

/// A nonlinear law: stiff start, softer past a knee (as fabrics' moment-curvature curves are).
BendingLaw nonlinear_law() {
  BendingLaw law;
  law.warp = BendingCurve::from_points({0, 0.01, 0.05, 0.2}, {0, 0.02, 0.04, 0.07}, "warp");
  law.weft.rigidity_N_mm = 0.7;
  return law;
}

/// Positions of a mesh made non-flat and distorted at random (amplitude a, seed).
std::vector<Vec3> distorted(const FabricMesh& m, double a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-a, a);
  std::vector<Vec3> x = m.x0;
  for (auto& p : x) p = p + Vec3{u(rng), u(rng), 4 * u(rng)};
  return x;
}
}  // namespace

TEST(WovenBending, DihedralAngleGradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    Vec3 x[4] = {{0, 0, 0}, {1, 0, 0}, {0.4, 1, 0}, {0.6, -1, 0}};
    for (auto& p : x) p = p + Vec3{u(rng), u(rng), u(rng)};
    Vec3 g[4];
    dihedral_angle(x[0], x[1], x[2], x[3], g);
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) {
        const double h = 1e-6;
        Vec3 xp[4], xm[4], dummy[4];
        for (int j = 0; j < 4; ++j) xp[j] = xm[j] = x[j];
        double* pp = c == 0 ? &xp[k].x : (c == 1 ? &xp[k].y : &xp[k].z);
        double* pm = c == 0 ? &xm[k].x : (c == 1 ? &xm[k].y : &xm[k].z);
        *pp += h;
        *pm -= h;
        const double fd = (dihedral_angle(xp[0], xp[1], xp[2], xp[3], dummy) -
                           dihedral_angle(xm[0], xm[1], xm[2], xm[3], dummy)) / (2 * h);
        const double an = c == 0 ? g[k].x : (c == 1 ? g[k].y : g[k].z);
        EXPECT_NEAR(an, fd, 1e-7) << "trial " << trial << " node " << k << " component " << c;
      }
  }
}

TEST(WovenBending, InternalForcesAreTheEnergyGradientOnDistortedPatches) {
  for (bool triangles : {false, true})
    for (double orientation : {0.0, 30.0}) {
      const FabricMesh m = mesh_rectangle({12, 9, {0, 0, 0}, 3, orientation, triangles});
      // the first two elements held rigid: the hinges beside them have a clamped side
      std::vector<char> rigid(m.elements(), 0);
      rigid[0] = rigid[1] = 1;
      const auto hs = hinges_of(m, rigid);
      ASSERT_FALSE(hs.empty());
      const BendingLaw law = nonlinear_law();
      const std::vector<Vec3> x = distorted(m, 0.4, 7);
      const auto f = total_forces(hs, law, x);
      double fmax = 0;
      for (const auto& v : f) fmax = std::max(fmax, norm(v));
      ASSERT_GT(fmax, 0);
      for (std::size_t n = 0; n < x.size(); ++n)
        for (int c = 0; c < 3; ++c) {
          const double h = 1e-6;
          std::vector<Vec3> xp = x, xm = x;
          (c == 0 ? xp[n].x : (c == 1 ? xp[n].y : xp[n].z)) += h;
          (c == 0 ? xm[n].x : (c == 1 ? xm[n].y : xm[n].z)) -= h;
          const double fd = (total_energy(hs, law, xp) - total_energy(hs, law, xm)) / (2 * h);
          const double an = c == 0 ? f[n].x : (c == 1 ? f[n].y : f[n].z);
          EXPECT_NEAR(an, fd, 2e-6 * fmax) << (triangles ? "triangles" : "quads") << " orientation " << orientation
                                           << " node " << n << " component " << c;
        }
    }
}

TEST(WovenBending, RigidMotionAndInPlaneShearBendNothing) {
  for (bool triangles : {false, true}) {
    const FabricMesh m = mesh_rectangle({12, 9, {0, 0, 0}, 3, 0, triangles});
    const auto hs = hinges_of(m);
    const BendingLaw law = nonlinear_law();
    // a rotation by 50 deg about an oblique axis and a translation
    const Vec3 axis = (1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1};
    const double a = 50 * std::numbers::pi / 180;
    std::vector<Vec3> rigid, sheared;
    for (const Vec3& X : m.x0) {
      const Vec3 r = std::cos(a) * X + std::sin(a) * cross(axis, X) + ((1 - std::cos(a)) * dot(axis, X)) * axis;
      rigid.push_back(r + Vec3{5, -3, 2});
      // picture-frame shear of 40 deg with a stretch: in the plane
      sheared.push_back({1.02 * X.x + std::sin(40 * std::numbers::pi / 180) * X.y, 0.99 * X.y, X.z});
    }
    for (const auto* x : {&rigid, &sheared}) {
      double fmax = 0;
      for (const auto& v : total_forces(hs, law, *x)) fmax = std::max(fmax, norm(v));
      EXPECT_LT(fmax, 1e-12) << (triangles ? "triangles" : "quads");
      EXPECT_LT(total_energy(hs, law, *x), 1e-15);
    }
  }
}

TEST(WovenBending, StripBentToAnArcGivesBackTheMomentCurvatureLaw) {
  // A strip along the warp of uneven element lengths wrapped on cylinders: the energy is the
  // interior hinges' area times W(kappa), and M = dE/dkappa / area matches the input law within
  // 1 % (the chord's error (kappa s)^2 / 24 is 0.2 % at the largest curvature).
  const BendingLaw law = nonlinear_law();
  FabricMesh m = mesh_rectangle({60, 6, {30, 0, 0}, 2, 0, false});
  // uneven spacing along x: x -> x + 0.5 sin(x), elements of 1.3 to 2.7 mm (kappa h <= 0.22)
  for (auto& p : m.x0) p.x += 0.5 * std::sin(p.x);
  const auto hs = hinges_of(m);
  double area = 0;
  for (const auto& h : hs)  // the edge hinges that bend the warp (the diagonals stay flat here)
    if (h.weight == 1) area += h.length0 * h.height0 * h.c2;
  for (double kappa : {0.004, 0.02, 0.08}) {
    auto wrapped = [&](double k) {
      std::vector<Vec3> x;
      for (const Vec3& X : m.x0) {
        const double phi = k * X.x;
        x.push_back({std::sin(phi) / k, X.y, (1 - std::cos(phi)) / k});
      }
      return x;
    };
    const double dk = 1e-4 * kappa;
    const double M = (total_energy(hs, law, wrapped(kappa + dk)) - total_energy(hs, law, wrapped(kappa - dk))) /
                     (2 * dk) / area;
    EXPECT_NEAR(M, law.warp.moment(kappa), 0.01 * law.warp.moment(kappa)) << "kappa " << kappa;
  }
}

TEST(WovenBending, StiffnessBoundCoversTheHessianOfDistortedCompressedHinges) {
  // The stable step takes each hinge's stiffness from hinge_stiffness_bound; it must bound the
  // Gershgorin row sums of the hinge's Hessian (finite differences of its forces) on states far
  // from flat: elements compressed to 0.2 along a yarn, rumpled by up to 3.2 mm on 5 mm.
  const FabricMesh m = mesh_rectangle({10, 10, {0, 0, 0}, 5, 0, false});
  const auto hs = hinges_of(m);
  BendingLaw law;
  law.warp = BendingCurve::constant(1.0);
  law.weft = BendingCurve::constant(0.5);
  std::mt19937 rng(5);
  double worst = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double amp = (trial % 4 + 1) * 0.8, squeeze = 0.2 + 0.2 * (trial % 5);
    std::uniform_real_distribution<double> u(-amp, amp);
    std::vector<Vec3> x = m.x0;
    for (auto& p : x) p = Vec3{squeeze * p.x + u(rng), p.y + u(rng), u(rng)};
    for (const auto& h : hs) {
      const int nodes[6] = {h.a, h.b, h.n[0], h.n[1], h.n[2], h.n[3]};
      std::vector<int> un;
      for (int k : nodes)
        if (std::find(un.begin(), un.end(), k) == un.end()) un.push_back(k);
      const int n = 3 * static_cast<int>(un.size());
      auto forces = [&](const std::vector<Vec3>& xx) {
        Vec3 f[6];
        hinge_forces(h, law, xx.data(), f);
        std::vector<double> out(static_cast<std::size_t>(n), 0.0);
        for (int q = 0; q < 6; ++q) {
          const auto i = static_cast<std::size_t>(std::find(un.begin(), un.end(), nodes[q]) - un.begin());
          out[3 * i] += f[q].x, out[3 * i + 1] += f[q].y, out[3 * i + 2] += f[q].z;
        }
        return out;
      };
      std::vector<double> row(static_cast<std::size_t>(n), 0.0);
      for (int j = 0; j < n; ++j) {
        std::vector<Vec3> xp = x, xm = x;
        Vec3& a = xp[static_cast<std::size_t>(un[static_cast<std::size_t>(j / 3)])];
        Vec3& b = xm[static_cast<std::size_t>(un[static_cast<std::size_t>(j / 3)])];
        (j % 3 == 0 ? a.x : (j % 3 == 1 ? a.y : a.z)) += 1e-6;
        (j % 3 == 0 ? b.x : (j % 3 == 1 ? b.y : b.z)) -= 1e-6;
        const auto fp = forces(xp), fm = forces(xm);
        for (int i = 0; i < n; ++i) row[static_cast<std::size_t>(i)] += std::abs(fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / 2e-6;
      }
      const double rmax = *std::max_element(row.begin(), row.end());
      worst = std::max(worst, rmax / hinge_stiffness_bound(h, law, x.data()));
    }
  }
  EXPECT_LT(worst, 1.0);
  std::cout << "largest Hessian row sum over the bound: " << worst << "\n";
}

TEST(WovenBending, BadMomentCurvatureTablesAreBadInput) {
  EXPECT_THROW(BendingCurve::from_points({0, 0.1}, {0, 0.1, 0.2}, "w"), wovenform::common::InputError);
  EXPECT_THROW(BendingCurve::from_points({0.01, 0.1}, {0, 0.1}, "w"), wovenform::common::InputError);
  EXPECT_THROW(BendingCurve::from_points({0, 0.1, 0.05}, {0, 0.1, 0.2}, "w"), wovenform::common::InputError);
  EXPECT_THROW(BendingCurve::from_points({0, 0.1, 0.2}, {0, 0.1, 0.05}, "w"), wovenform::common::InputError);
}
