// Verification of the modes transverse law (compaction, distortion at constant area, longitudinal
// shear apart): its stress is the gradient of its energy, each mode sees its own modulus only,
// the element tangent matches finite differences, a rigid rotation leaves no stress, and a closed
// strain cycle does no work (where the paper's crushing law (3.1), coupled to the fibre strain,
// does some).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "meso/elements/hex8.hpp"
#include "tests/meso/hex8_fixture.hpp"

using namespace wovenform::meso;

namespace {
YarnParams modes_yarn() {
  YarnParams p;
  p.transverse = TransverseLaw::modes;
  p.E1 = 1.0e4;
  p.E0_crush = 0;
  p.K_comp = 3.0;
  p.comp_exponent = 12.0;
  p.G23 = 0.4;  // distortion
  p.G12 = 0.9;
  p.G13 = 0.7;
  return p;
}
Nodes8 cube() {
  Nodes8 X;
  const double c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int a = 0; a < 8; ++a) X.col(a) = Eigen::Vector3d(c[a][0], c[a][1], c[a][2]);
  X.col(2) += Eigen::Vector3d(0.15, 0.1, -0.05);
  X.col(4) += Eigen::Vector3d(0.1, -0.08, 0.12);
  X.col(6) += Eigen::Vector3d(-0.12, 0.07, 0.1);
  return X;
}
Nodes8 affine(const Nodes8& X, const Eigen::Matrix3d& A) { return A * X - X; }
}  // namespace

TEST(YarnModes, StressIsTheGradientOfTheEnergy) {
  const YarnParams p = modes_yarn();
  for (double compaction : {-0.2, 0.03}) {  // stiffening branch and linear branch
    Eigen::Matrix3d e;
    e << 0.004, 0.02, -0.01, 0.02, compaction, 0.03, -0.01, 0.03, 0.5 * compaction - 0.01;
    const Eigen::Matrix3d s = detail::modes_stress<double>(p, e);
    double worst = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        // energy as a function of a symmetric pair (i, j): d/d e_ij of W with e_ij = e_ji moved
        // together is s_ij + s_ji (i != j) or s_ii
        const double h = 1e-6;
        Eigen::Matrix3d ep = e, em = e;
        ep(i, j) += h, em(i, j) -= h;
        if (i != j) ep(j, i) += h, em(j, i) -= h;
        const double dW = (modes_energy(p, ep) - modes_energy(p, em)) / (2 * h);
        const double expect = i == j ? s(i, i) : 2 * s(i, j);
        worst = std::max(worst, std::abs(dW - expect) / (std::abs(expect) + 1e-3));
      }
    std::printf("[modes energy] compaction %.2f: largest relative error %.2e\n", compaction, worst);
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(YarnModes, EachModeSeesItsOwnModulus) {
  const YarnParams p = modes_yarn();
  const double e = 1e-3;
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
  d(1, 1) = e, d(2, 2) = -e;  // distortion of the section at constant area
  Eigen::Matrix3d s = detail::modes_stress<double>(p, d);
  EXPECT_NEAR(s(1, 1), 2 * p.G23 * e, 1e-15);
  EXPECT_NEAR(s(2, 2), -2 * p.G23 * e, 1e-15);
  EXPECT_NEAR(s(0, 0), 0.0, 1e-15);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(1, 1) = c(2, 2) = -e;  // compaction, small: the modulus at rest
  s = detail::modes_stress<double>(p, c);
  EXPECT_NEAR(s(1, 1), -2 * e * p.K_comp, 2 * e * p.K_comp * p.comp_exponent * e * 1.1);
  EXPECT_NEAR(s(1, 1), s(2, 2), 1e-15);  // no distortion
  // compacted to 80 % of the area (eA = ln 0.8): tangent K exp(-n eA) = K (Vf / Vf0)^n
  Eigen::Matrix3d c2 = Eigen::Matrix3d::Zero();
  c2(1, 1) = c2(2, 2) = 0.5 * std::log(0.8);
  Eigen::Matrix3d c3 = c2;
  c3(1, 1) += 0.5e-7, c3(2, 2) += 0.5e-7;
  const double K =
      (detail::modes_stress<double>(p, c3)(1, 1) - detail::modes_stress<double>(p, c2)(1, 1)) /
      1e-7;
  EXPECT_NEAR(K / (p.K_comp * std::pow(1 / 0.8, p.comp_exponent)), 1.0, 1e-5);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = l(1, 0) = e;  // longitudinal shear
  s = detail::modes_stress<double>(p, l);
  EXPECT_NEAR(s(0, 1), 2 * p.G12 * e, 1e-15);
  EXPECT_NEAR(s(1, 1) + s(2, 2) + s(0, 0), 0.0, 1e-15);
}

class YarnModesElement : public ::testing::TestWithParam<HexIntegration> {};

TEST_P(YarnModesElement, TangentMatchesCentralDifferences) {
  Hex8Settings set{GetParam(), YarnFrame::fibre, 5.0};
  const YarnParams mat = modes_yarn();
  const Hex8Reference ref =
      make_hex8_reference(cube(), Eigen::Vector3d(1, 0.3, 0.1), Eigen::Vector3d(0, 1, 0));
  Eigen::Matrix3d A1;  // compacts the section (stiffening branch) and shears it
  A1 << 1.02, 0.1, 0.02, -0.05, 0.9, 0.04, 0.03, -0.02, 0.92;
  std::array<YarnPointState, 8> s0{};
  Hex8Result r0;
  std::srand(7);
  const Nodes8 u_n = affine(ref.X, A1) + 0.01 * Nodes8::Random();
  hex8_evaluate(ref, set, mat, Nodes8::Zero(), u_n, s0.data(), false, r0);
  const Nodes8 u1 = u_n + 0.03 * Nodes8::Random();
  Hex8Result r;
  hex8_evaluate(ref, set, mat, u_n, u1, r0.state.data(), true, r);
  const Mat24 K_fd = test::hex8_fd_tangent(ref, set, mat, u_n, u1, r0.state.data());
  const double rel = (r.K - K_fd).norm() / K_fd.norm();
  std::printf("[modes tangent %s] |K - K_fd| / |K_fd| = %.2e\n", to_string(GetParam()).c_str(),
              rel);
  EXPECT_LT(rel, 1e-5);
  EXPECT_GT(r.f.norm(), 0.1);
}

/// Rigid rotation by 90 degrees about a skew axis in 10 increments: from rest no stress appears;
/// from a pre-strain with equal transverse strains the stress rotates with the body exactly. With
/// unequal transverse strains the fibre frame (3.3), the minimal rotation e1^0 -> kappa_1, does
/// not carry the twist about the fibre (as for the crushing law, test_hex8.cpp): the fibre axis,
/// the fibre stress and the principal stresses are exact, the transverse axes are not.
TEST_P(YarnModesElement, RigidRotationLeavesTheStressRotatedOnly) {
  Hex8Settings set{GetParam(), YarnFrame::fibre, 5.0};
  const YarnParams mat = modes_yarn();
  const Hex8Reference ref =
      make_hex8_reference(cube(), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  for (int load = 0; load < 3; ++load) {
    Eigen::Matrix3d U = Eigen::Matrix3d::Identity();
    if (load == 1) U(0, 0) = 1.01, U(1, 1) = 0.97, U(2, 2) = 0.97;
    if (load == 2) U(0, 0) = 1.01, U(1, 1) = 0.97, U(2, 2) = 1.005;
    Hex8Result first;
    const Hex8Result r = test::hex8_stretch_then_rotate(ref, set, mat, U, axis, first);
    const Eigen::Matrix3d sigma0 = first.sigma[0];
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, axis).toRotationMatrix();
    const double scale = load ? sigma0.norm() : 1.0;
    const double err = (r.sigma[0] - R * sigma0 * R.transpose()).norm() / scale;
    const Eigen::Vector3d fib = R * Eigen::Vector3d::UnitX();
    const double err_fibre = std::abs(fib.dot(r.sigma[0] * fib) - sigma0(0, 0)) / scale;
    const Eigen::Vector3d ev =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(r.sigma[0]).eigenvalues();
    const Eigen::Vector3d ev0 =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma0).eigenvalues();
    std::printf(
        "[modes rotation %s load=%d] |sigma - R sigma0 R^T| / scale = %.2e, fibre stress "
        "error %.2e, principal stresses %.2e\n",
        to_string(GetParam()).c_str(), load, err, err_fibre, (ev - ev0).norm() / scale);
    EXPECT_LT(err_fibre, 1e-9);
    EXPECT_LT((ev - ev0).norm() / scale, 1e-9);
    if (load < 2)
      EXPECT_LT(err, 1e-9);
    else
      EXPECT_GT(err, 1e-6);  // the twist limitation of (3.3), documented above
  }
}

INSTANTIATE_TEST_SUITE_P(Integration, YarnModesElement,
                         ::testing::Values(HexIntegration::uniform_strain, HexIntegration::full));

/// A closed cycle of the deformation gradient (stretch the fibre, compact the section by 23 %,
/// distort and shear it, and back the other way round a loop). The modes law's stress is a
/// function of the cumulated frame strain, and that strain (the paper's (3.8)) is exact for the
/// fibre but only nearly path independent across the section: after the loop a small stress and
/// net work remain whatever the number of increments (measured: 1.2e-2 MPa of a 0.9 MPa peak,
/// 1.2e-3 mJ of 0.86 mJ stored). The crushing law, whose modulus (3.1) depends on the fibre strain
/// too, does work of the order of the stored energy on the same loop.
TEST(YarnModes, ClosedCycleDoesNearlyNoWork) {
  const Hex8Reference ref =
      make_hex8_reference(cube(), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  auto path = [](double t) {  // a loop in F, t in [0, 1], F(0) = F(1) = I
    const double a = std::sin(M_PI * t), b = std::sin(2 * M_PI * t);
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(0, 0) += 0.01 * a;
    F(1, 1) += -0.15 * a + 0.05 * b;
    F(2, 2) += -0.1 * a - 0.05 * b;
    F(1, 2) += 0.1 * b;
    F(0, 1) += 0.05 * a * a;
    return F;
  };
  struct Cycle {
    double work = 0, stored_mid = 0, peak_stress = 0, end_stress = 0;
  };
  auto cycle = [&](const YarnParams& mat, int steps) {
    Hex8Settings set{HexIntegration::uniform_strain, YarnFrame::fibre, 0.0};
    std::array<YarnPointState, 8> s{};
    Hex8Result r;
    Nodes8 u = Nodes8::Zero();
    Cycle c;
    for (int n = 1; n <= steps; ++n) {
      const Nodes8 u1 = affine(ref.X, path(static_cast<double>(n) / steps));
      hex8_evaluate(ref, set, mat, u, u1, s.data(), false, r);
      c.work += r.work_increment;
      if (2 * n == steps) c.stored_mid = c.work;
      c.peak_stress = std::max(c.peak_stress, r.sigma[0].norm());
      s = r.state;
      u = u1;
    }
    c.end_stress = r.sigma[0].norm();
    return c;
  };
  const Cycle m200 = cycle(modes_yarn(), 200), m800 = cycle(modes_yarn(), 800);
  YarnParams crushing;
  crushing.E1 = 1.0e4;
  crushing.E_eps = 2.0;
  crushing.E0_crush = 1.0e6;
  crushing.G12 = crushing.G13 = crushing.G23 = 0.7;
  const Cycle c800 = cycle(crushing, 800);
  std::printf(
      "[modes cycle] end stress %.2e / %.2e MPa (200 / 800 steps) of a %.2e MPa peak, net "
      "work %.2e / %.2e mJ of %.3e mJ at mid-loop; crushing law: end stress %.2e MPa of "
      "%.2e, net work %.2e mJ of %.3e mJ\n",
      m200.end_stress, m800.end_stress, m800.peak_stress, m200.work, m800.work, m800.stored_mid,
      c800.end_stress, c800.peak_stress, c800.work, c800.stored_mid);
  EXPECT_LT(m800.end_stress, 0.03 * m800.peak_stress);
  EXPECT_LT(std::abs(m800.work), 3e-3 * m800.stored_mid);
  EXPECT_NEAR(m800.work, m200.work, 0.1 * std::abs(m200.work));  // not a step-size error
  EXPECT_GT(std::abs(c800.work), 100 * std::abs(m800.work));
  EXPECT_GT(c800.end_stress, 100 * m800.end_stress);
}
