// The physical hourglass control of the one-point hexahedron (meso/elements/hex8.hpp): tangent
// against finite differences, rigid rotation of a deformed element, a closed cycle that does no
// work, and pure bending of a beam against its exact solution.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <vector>

#include "meso/elements/hex8.hpp"
#include "tests/meso/hex8_fixture.hpp"

using namespace wovenform::meso;

namespace {
using test::box;
using test::distorted_cube;
/// The modes law with stiffening compaction (the shipped cells' law).
YarnParams modes_yarn() {
  YarnParams p;
  p.transverse = TransverseLaw::modes;
  p.E1 = 1.0e4;
  p.E_eps = 10;
  p.G12 = p.G13 = 2.0;
  p.G23 = 1.5;
  p.K_comp = 3.0;
  p.comp_exponent = 10;
  return p;
}
Hex8Settings physical() {
  Hex8Settings s;
  s.hourglass = HourglassControl::physical;
  return s;
}
/// A non-affine displacement: every hourglass vector and some stretch.
Nodes8 wobble(const Hex8Reference& ref, double a) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(0, 0) += 0.2 * a, A(1, 1) -= 0.6 * a, A(2, 2) -= 0.4 * a, A(1, 2) += 0.1 * a;
  Nodes8 u = A * ref.X - ref.X;
  Eigen::Matrix<double, 3, 4> amp;
  amp << 0.02, -0.01, 0.03, 0.015, -0.025, 0.01, 0.02, -0.01, 0.01, 0.03, -0.02, 0.005;
  Eigen::Matrix<double, 8, 4> G;  // the unscaled hourglass base vectors
  for (int k = 0; k < 8; ++k) {
    const double n0 = (k == 1 || k == 2 || k == 5 || k == 6) ? 1 : -1;
    const double n1 = (k == 2 || k == 3 || k == 6 || k == 7) ? 1 : -1;
    const double n2 = k >= 4 ? 1 : -1;
    G.row(k) << n0 * n1, n1 * n2, n2 * n0, n0 * n1 * n2;
  }
  return u + a * amp * G.transpose();
}
}  // namespace

/// The modes' stiffness by its definition: each mode's assumed strain, term by term, through the
/// energy (1/2) eps : C : eps, against the closed form of the element.
TEST(Hex8PhysicalHourglass, StiffnessIsItsDefinition) {
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0.3, 0.1), Eigen::Vector3d(0, 1, 0));
  YarnModuli m;
  m.Cn << 1e4, 3, 2, 3, 7, 1.5, 2, 1.5, 6;
  m.G = Eigen::Vector3d(1.1, 1.7, 2.3);
  const int vars[4][3] = {{0, 1, -1}, {1, 2, -1}, {2, 0, -1}, {0, 1, 2}};
  auto energy2 = [&](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {  // a : C : b
    return a.diagonal().dot(m.Cn * b.diagonal()) +
           4 * (m.G(0) * a(1, 2) * b(1, 2) + m.G(1) * a(0, 2) * b(0, 2) + m.G(2) * a(0, 1) * b(0, 1));
  };
  const auto K = physical_hourglass_stiffness(ref, m);
  int bending_modes = 0;
  for (int a = 0; a < 4; ++a) {
    Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
    for (int v = 0; v < 3 && vars[a][v] >= 0; ++v) {
      const Eigen::Vector3d g = ref.G_mat.col(vars[a][v]);
      std::array<Eigen::Matrix3d, 3> eps;
      for (int j = 0; j < 3; ++j) {
        const int nat = ref.natural_axis[j];
        const bool bending = a < 3 && (nat == vars[a][0] || nat == vars[a][1]);
        bending_modes += bending && v == 0;
        eps[j].setZero();
        if (bending) {
          eps[j](j, j) = g(j);
        } else {
          eps[j].row(j) += 0.5 * g.transpose();
          eps[j].col(j) += 0.5 * g;
        }
      }
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l)
          D(j, l) += ref.volume * (a < 3 ? 1.0 / 3 : 1.0 / 9) * energy2(eps[j], eps[l]);
    }
    EXPECT_LT((K[a] - D).norm(), 1e-12 * D.norm()) << "mode " << a;
    EXPECT_LT((K[a] - K[a].transpose()).norm(), 1e-12 * D.norm());
  }
  EXPECT_EQ(bending_modes, 6);  // two per displacement direction
}

TEST(Hex8PhysicalHourglass, TangentMatchesCentralDifferences) {
  for (int law = 0; law < 2; ++law) {
    YarnParams mat = modes_yarn();
    if (law == 1) {  // the paper's crushing law
      mat = YarnParams{};
      mat.E1 = 1e4, mat.E_eps = 20, mat.E0_crush = 5e5, mat.nu12 = 0.2, mat.nu13 = 0.1;
      mat.nu23 = 0.1, mat.G12 = 5, mat.G13 = 4, mat.G23 = 3;
    }
    const Hex8Reference ref =
        make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0.3, 0.1), Eigen::Vector3d(0, 1, 0));
    std::array<YarnPointState, 8> s0{};
    Hex8Result r0, r;
    const Nodes8 u_n = wobble(ref, 1.0);
    hex8_evaluate(ref, physical(), mat, Nodes8::Zero(), u_n, s0.data(), false, r0);
    const Nodes8 u1 = u_n + 0.3 * wobble(ref, 0.5) + 0.01 * Nodes8::Random();
    hex8_evaluate(ref, physical(), mat, u_n, u1, r0.state.data(), true, r);
    const Mat24 K_fd = test::hex8_fd_tangent(ref, physical(), mat, u_n, u1, r0.state.data());
    const double rel = (r.K - K_fd).norm() / K_fd.norm();
    std::printf("[physical hourglass tangent, %s law] |K - K_fd| / |K_fd| = %.2e, hourglass work "
                "%.3e mJ\n", law ? "crushing" : "modes", rel, r.hourglass_energy);
    EXPECT_LT(rel, 1e-6);
    EXPECT_GT(r0.state[0].hg_f.norm(), 1e-3);  // the modes are really loaded
    EXPECT_GT(r.hourglass_energy, 0);
  }
}

/// Deformed with every mode loaded, then turned rigidly by 90 degrees in 10 increments: the
/// modes' forces turn with the body and their work does not change. (Green-Naghdi axes, so that
/// the centre's stress turns exactly too: the fibre frame's twist is Hex8Objectivity's matter.)
TEST(Hex8PhysicalHourglass, RigidRotationOfADeformedElement) {
  const YarnParams mat = modes_yarn();
  Hex8Settings set = physical();
  set.frame = YarnFrame::green_naghdi;
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  std::array<YarnPointState, 8> s{};
  Hex8Result first, r;
  const Nodes8 u0 = wobble(ref, 1.0);
  hex8_evaluate(ref, set, mat, Nodes8::Zero(), u0, s.data(), false, first);
  s = first.state;
  Nodes8 u = u0;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  for (int n = 1; n <= 10; ++n) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2 * n / 10, axis).toRotationMatrix();
    const Nodes8 u1 = R * (ref.X + u0) - ref.X;
    hex8_evaluate(ref, set, mat, u, u1, s.data(), false, r);
    s = r.state;
    u = u1;
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, axis).toRotationMatrix();
  Vec24 f_rot;
  for (int a = 0; a < 8; ++a) f_rot.segment<3>(3 * a) = R * first.f.segment<3>(3 * a);
  const double err_q = (r.state[0].hg_q - first.state[0].hg_q).norm() / first.state[0].hg_q.norm();
  const double err_w = std::abs(r.hourglass_energy - first.hourglass_energy) / first.hourglass_energy;
  const double err_f = (r.f - f_rot).norm() / first.f.norm();
  std::printf("[physical hourglass, 90 deg rotation] amplitude change %.2e, work change %.2e, "
              "force error %.2e\n", err_q, err_w, err_f);
  EXPECT_LT(err_q, 1e-10);
  EXPECT_LT(err_w, 1e-10);
  EXPECT_LT(err_f, 1e-9);
}

/// Constant moduli (crushing law without crushing): there and back along a path through every
/// mode, with a rotation on the way, the modes' forces and work return to zero.
TEST(Hex8PhysicalHourglass, ClosedCycleDoesNoWork) {
  YarnParams mat;
  mat.E1 = 1e4, mat.E_eps = 5, mat.E0_crush = 0, mat.G12 = mat.G13 = 2, mat.G23 = 1;
  const Hex8Reference ref =
      make_hex8_reference(distorted_cube(), Eigen::Vector3d(1, 0.2, 0), Eigen::Vector3d(0, 1, 0));
  std::array<YarnPointState, 8> s{};
  Hex8Result r;
  Nodes8 u = Nodes8::Zero();
  double peak = 0;
  const int steps = 40;
  for (int n = 1; n <= steps; ++n) {
    const double t = static_cast<double>(n) / steps;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.8 * std::sin(M_PI * t), Eigen::Vector3d(0, 0.6, 0.8))
                                  .toRotationMatrix();
    const Nodes8 u1 = R * (ref.X + wobble(ref, std::sin(M_PI * t))) - ref.X;
    hex8_evaluate(ref, physical(), mat, u, u1, s.data(), false, r);
    s = r.state;
    u = u1;
    peak = std::max(peak, r.hourglass_energy);
  }
  std::printf("[physical hourglass, closed cycle] work at the end %.2e of the peak %.3e mJ, "
              "|Q| %.2e N\n", r.hourglass_energy / peak, peak, r.state[0].hg_f.norm());
  EXPECT_GT(peak, 1e-4);
  EXPECT_LT(std::abs(r.hourglass_energy) / peak, 1e-3);  // midpoint rule, 40 steps
  EXPECT_LT(r.state[0].hg_f.norm(), 1e-10);
}

/// A beam of one-point elements along its fibres (length L, height H, width W; one element
/// through H and W) clamped at x = 0 and bent by an end couple M. Exact (Euler-Bernoulli is exact
/// for pure bending): end rotation M L / (E1 I), I = W H^3 / 12. The physical control has it on
/// one element and on four; the stiffness control does not (its value is printed).
TEST(Hex8PhysicalHourglass, PureBendingOfABeamIsExact) {
  YarnParams mat;
  mat.E1 = 1e4, mat.E_eps = 1, mat.E0_crush = 0, mat.G12 = mat.G13 = mat.G23 = 1;
  const double L = 4, H = 0.5, W = 1, M = 2.0;
  const double exact = M * L / (mat.E1 * W * H * H * H / 12);
  for (int control = 0; control < 2; ++control)
    for (int n : {1, 4}) {
      Hex8Settings set = physical();
      if (control == 1) set.hourglass = HourglassControl::stiffness, set.hourglass_modulus = 1e-3 * mat.E1;
      // nodes (i, j, k): i along x (n + 1), j along y (2), k along z (2)
      auto node = [&](int i, int j, int k) { return (i * 2 + j) * 2 + k; };
      const int nn = (n + 1) * 4;
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * nn, 3 * nn);
      for (int e = 0; e < n; ++e) {
        const Hex8Reference ref = make_hex8_reference(box(L / n, H, W, e * L / n),
                                                      Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
        // VTK order: (x, y, z) corners of box() -> (i, j, k)
        const int map[8] = {node(e, 0, 0),     node(e + 1, 0, 0), node(e + 1, 1, 0), node(e, 1, 0),
                            node(e, 0, 1),     node(e + 1, 0, 1), node(e + 1, 1, 1), node(e, 1, 1)};
        std::array<YarnPointState, 8> s{};
        Hex8Result r;
        hex8_evaluate(ref, set, mat, Nodes8::Zero(), Nodes8::Zero(), s.data(), true, r);
        for (int a = 0; a < 8; ++a)
          for (int b = 0; b < 8; ++b)
            K.block<3, 3>(3 * map[a], 3 * map[b]) += r.K.block<3, 3>(3 * a, 3 * b);
      }
      Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * nn);
      const double F = M / (2 * H);  // +F at the two top end nodes, -F at the two bottom ones
      for (int k = 0; k < 2; ++k) f[3 * node(n, 1, k)] = F, f[3 * node(n, 0, k)] = -F;
      std::vector<int> free;
      for (int d = 12; d < 3 * nn; ++d) free.push_back(d);  // the nodes at x = 0 clamped
      Eigen::MatrixXd Kf(free.size(), free.size());
      Eigen::VectorXd ff(free.size());
      for (size_t a = 0; a < free.size(); ++a) {
        ff[a] = f[free[a]];
        for (size_t b = 0; b < free.size(); ++b) Kf(a, b) = K(free[a], free[b]);
      }
      const Eigen::VectorXd uf = Kf.fullPivLu().solve(ff);
      Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * nn);
      for (size_t a = 0; a < free.size(); ++a) u[free[a]] = uf[a];
      const double theta = (u[3 * node(n, 1, 0)] - u[3 * node(n, 0, 0)]) / H;
      std::printf("[pure bending, %s control, %d element(s)] end rotation %.6e rad, exact %.6e "
                  "(ratio %.4f)\n", control ? "stiffness (1e-3 E1)" : "physical", n, theta, exact,
                  theta / exact);
      if (control == 0) EXPECT_NEAR(theta / exact, 1.0, 1e-6);
      else EXPECT_GT(std::abs(theta / exact - 1.0), 0.5);
    }
}
