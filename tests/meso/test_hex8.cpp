// Verification of the hexahedron + yarn law at element level: finite-difference tangent,
// objectivity under a 90 degree rigid rotation, fibre frame against Green-Naghdi in simple shear.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "meso/elements/hex8.hpp"
#include "tests/meso/hex8_fixture.hpp"

using namespace wovenform::meso;

namespace {
using test::distorted_cube;
Nodes8 unit_cube() { return test::box(1, 1, 1); }
YarnParams yarn() {
  YarnParams p;
  p.E1 = 1.0e4;
  p.E_eps = 20.0;
  p.E0_crush = 5.0e5;  // crushing active once the fibres stretch (3.1)
  p.nu12 = 0.2;
  p.nu13 = 0.1;
  p.nu23 = 0.1;
  p.G12 = 5.0;
  p.G13 = 4.0;
  p.G23 = 3.0;
  return p;
}
/// Nodal displacements of the homogeneous motion x = A X.
Nodes8 affine(const Nodes8& X, const Eigen::Matrix3d& A) { return A * X - X; }
}  // namespace

class Hex8Tangent : public ::testing::TestWithParam<std::tuple<HexIntegration, YarnFrame>> {};

TEST_P(Hex8Tangent, MatchesCentralDifferences) {
  const auto [integration, frame] = GetParam();
  Hex8Settings set{integration, frame, 50.0};
  const YarnParams mat = yarn();
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0.3, 0.1), Eigen::Vector3d(0, 1, 0));
  // A converged state with stress and strain history: one increment from the reference.
  Eigen::Matrix3d A1;
  A1 << 1.03, 0.1, 0.02, -0.05, 0.97, 0.04, 0.03, -0.02, 1.01;
  std::array<YarnPointState, 8> s0{};
  Hex8Result r0;
  const Nodes8 u_n = affine(ref.X, A1) + 0.01 * Nodes8::Random();
  hex8_evaluate(ref, set, mat, Nodes8::Zero(), u_n, s0.data(), false, r0);
  // The trial point: another non-affine increment.
  const Nodes8 u1 = u_n + 0.03 * Nodes8::Random();
  Hex8Result r;
  hex8_evaluate(ref, set, mat, u_n, u1, r0.state.data(), true, r);
  const Mat24 K_fd = test::hex8_fd_tangent(ref, set, mat, u_n, u1, r0.state.data());
  const double rel = (r.K - K_fd).norm() / K_fd.norm();
  std::printf("[tangent %s/%s] |K - K_fd| / |K_fd| = %.2e, |K| = %.3e N/mm, asym %.2e\n",
              to_string(integration).c_str(), to_string(frame).c_str(), rel, K_fd.norm(),
              (r.K - r.K.transpose()).norm() / r.K.norm());
  EXPECT_LT(rel, 1e-5);
  EXPECT_GT(r.f.norm(), 1.0);  // the state is really loaded
}

INSTANTIATE_TEST_SUITE_P(
    AllOptions, Hex8Tangent,
    ::testing::Combine(::testing::Values(HexIntegration::uniform_strain, HexIntegration::full),
                       ::testing::Values(YarnFrame::fibre, YarnFrame::green_naghdi,
                                         YarnFrame::jaumann)));

class Hex8Objectivity : public ::testing::TestWithParam<std::tuple<HexIntegration, YarnFrame>> {};

/// Rigid rotation by 90 degrees (about a skew axis) in 10 increments. From zero stress the stress
/// stays zero. From a pre-stretch the stress must rotate with the body: exactly for every frame
/// when the material and the transverse state are transversely isotropic. For an orthotropic
/// transverse state the fibre frame (3.3) is the minimal rotation e1^0 -> kappa_1, which does not
/// carry the twist about the fibre: the fibre axis, the fibre stress and the principal stresses
/// are exact, the transverse axes are not (the error is printed).
TEST_P(Hex8Objectivity, RigidRotationNinetyDegrees) {
  const auto [integration, frame] = GetParam();
  Hex8Settings set{integration, frame, 50.0};
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  for (int load = 0; load < 3; ++load) {
    YarnParams mat = yarn();
    Eigen::Matrix3d U = Eigen::Matrix3d::Identity();
    if (load == 1) {  // transversely isotropic material and state
      mat.nu13 = mat.nu12;
      mat.G13 = mat.G12;
      U(0, 0) = 1.01, U(1, 1) = 0.98, U(2, 2) = 0.98;
    }
    if (load == 2) U(0, 0) = 1.01, U(1, 1) = 0.98;  // orthotropic transverse state
    Hex8Result first;
    const Hex8Result r = test::hex8_stretch_then_rotate(ref, set, mat, U, axis, first);
    const Eigen::Matrix3d sigma0 = first.sigma[0];
    const Vec24 f0 = first.f;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, axis).toRotationMatrix();
    const double scale = load ? sigma0.norm() : mat.E1;
    const double err = (r.sigma[0] - R * sigma0 * R.transpose()).norm() / scale;
    Vec24 f_rot;  // internal forces must rotate too (hourglass included)
    for (int a = 0; a < 8; ++a) f_rot.segment<3>(3 * a) = R * f0.segment<3>(3 * a);
    const double err_f = (r.f - f_rot).norm() / std::max(f0.norm(), 1.0);
    const Eigen::Vector3d fib = R * Eigen::Vector3d::UnitX();
    const double err_fibre = std::abs(fib.dot(r.sigma[0] * fib) - sigma0(0, 0)) / scale;
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(r.sigma[0]).eigenvalues();
    const Eigen::Vector3d ev0 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma0).eigenvalues();
    std::printf("[rotation %s/%s load=%d] |sigma - R sigma0 R^T| / |sigma0| = %.2e, "
                "|sigma| = %.3e MPa, fibre stress error %.2e, force error %.2e\n",
                to_string(integration).c_str(), to_string(frame).c_str(), load, err,
                r.sigma[0].norm(), err_fibre, err_f);
    EXPECT_LT(err_fibre, 1e-9);
    EXPECT_LT((ev - ev0).norm() / scale, 1e-9);
    EXPECT_LT((r.frame[0].col(0) - fib).norm(), 1e-9);  // every frame here keeps kappa_1 = R e1
    if (frame != YarnFrame::fibre || load < 2) {
      EXPECT_LT(err, 1e-9);
      EXPECT_LT(err_f, 1e-9);
    } else {
      EXPECT_GT(err, 1e-6);  // documents the twist limitation of (3.3); see the comment above
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllOptions, Hex8Objectivity,
    ::testing::Combine(::testing::Values(HexIntegration::uniform_strain, HexIntegration::full),
                       ::testing::Values(YarnFrame::fibre, YarnFrame::green_naghdi,
                                         YarnFrame::jaumann)));

/// Simple shear x = X + gamma Y of one element, fibres along x (the fibres slide on each other,
/// they neither stretch nor rotate). The fibre frame keeps kappa_1 on the deformed fibre F e1 and
/// gives no fibre stress; Green-Naghdi and Jaumann rotate their stiff axis by about gamma/2 and
/// load it with a large spurious fibre stress.
TEST(Hex8SimpleShear, FibreFrameFollowsTheFibreGreenNaghdiDoesNot) {
  const YarnParams mat = yarn();
  const double gamma_end = 0.5;
  const int steps = 50;
  double fibre_stress[3], axis_angle[3];
  const YarnFrame frames[3] = {YarnFrame::fibre, YarnFrame::green_naghdi, YarnFrame::jaumann};
  for (int f = 0; f < 3; ++f) {
    Hex8Settings set{HexIntegration::uniform_strain, frames[f], 50.0};
    const Hex8Reference ref =
        make_hex8_reference(unit_cube(), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
    std::array<YarnPointState, 8> s{};
    Hex8Result r;
    Nodes8 u = Nodes8::Zero();
    for (int n = 1; n <= steps; ++n) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
      A(0, 1) = gamma_end * n / steps;
      const Nodes8 u1 = affine(ref.X, A);
      hex8_evaluate(ref, set, mat, u, u1, s.data(), false, r);
      s = r.state;
      u = u1;
    }
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    A(0, 1) = gamma_end;
    const Eigen::Vector3d fibre = (A * Eigen::Vector3d::UnitX()).normalized();
    axis_angle[f] = std::acos(std::min(1.0, std::abs(r.frame[0].col(0).dot(fibre))));
    fibre_stress[f] = fibre.dot(r.sigma[0] * fibre);
    std::printf("[simple shear gamma=%.2f %s] angle(kappa1, F e1) = %.4f rad, "
                "sigma_ff = %.4e MPa, sigma_xy = %.4e MPa\n",
                gamma_end, to_string(frames[f]).c_str(), axis_angle[f], fibre_stress[f],
                r.sigma[0](0, 1));
  }
  EXPECT_LT(axis_angle[0], 1e-12);
  EXPECT_NEAR(axis_angle[1], std::atan(gamma_end / 2), 1e-6);  // polar rotation of simple shear
  EXPECT_GT(axis_angle[2], 0.2);
  // Fibre frame: no fibre stretch, so the fibre stress is of the order of the shear modulus.
  EXPECT_LT(std::abs(fibre_stress[0]), 10 * mat.G12);
  // Green-Naghdi loads the stiff axis: hundreds of times more.
  EXPECT_GT(std::abs(fibre_stress[1]), 100 * std::abs(fibre_stress[0]));
  EXPECT_GT(std::abs(fibre_stress[1]), 0.01 * mat.E1);
}

TEST(Hex8Reference, RejectsInvertedElement) {
  Nodes8 X = unit_cube();
  X.col(0).swap(X.col(4));
  X.col(1).swap(X.col(5));
  X.col(2).swap(X.col(6));
  X.col(3).swap(X.col(7));
  EXPECT_THROW(make_hex8_reference(X, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()),
               wovenform::common::InputError);
}

TEST(Hex8Hourglass, VectorsAreOrthogonalToLinearFields) {
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  // gamma . X_j = 0 and gamma . 1 = 0: affine motions carry no hourglass force.
  EXPECT_LT((ref.X * ref.gamma).norm(), 1e-13);
  EXPECT_LT((Eigen::Matrix<double, 1, 8>::Ones() * ref.gamma).norm(), 1e-13);
  EXPECT_LT((ref.B0 * ref.X.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-13);
}
