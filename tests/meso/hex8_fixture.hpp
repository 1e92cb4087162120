#pragma once
/// Shared by the element tests: the tangent of hex8_evaluate by central differences of its force.
#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "meso/elements/hex8.hpp"

namespace wovenform::meso::test {

/// The box [x0, x0 + lx] x [0, ly] x [0, lz] in VTK node order [mm].
inline Nodes8 box(double lx, double ly, double lz, double x0 = 0) {
  Nodes8 X;
  const double c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int a = 0; a < 8; ++a) X.col(a) = Eigen::Vector3d(x0 + lx * c[a][0], ly * c[a][1], lz * c[a][2]);
  return X;
}
/// The unit cube with three nodes moved: no face is planar.
inline Nodes8 distorted_cube() {
  Nodes8 X = box(1, 1, 1);
  X.col(2) += Eigen::Vector3d(0.15, 0.1, -0.05);
  X.col(4) += Eigen::Vector3d(0.1, -0.08, 0.12);
  X.col(6) += Eigen::Vector3d(-0.12, 0.07, 0.1);
  return X;
}

/// df/du_{n+1} at u1 from (u_n, state_n) by central differences with step h [N/mm].
inline Mat24 hex8_fd_tangent(const Hex8Reference& ref, const Hex8Settings& set,
                             const YarnParams& mat, const Nodes8& u_n, const Nodes8& u1,
                             const YarnPointState* state_n, double h = 1e-6) {
  Mat24 K;
  for (int c = 0; c < 24; ++c) {
    Nodes8 up = u1, um = u1;
    up(c % 3, c / 3) += h;
    um(c % 3, c / 3) -= h;
    Hex8Result rp, rm;
    hex8_evaluate(ref, set, mat, u_n, up, state_n, false, rp);
    hex8_evaluate(ref, set, mat, u_n, um, state_n, false, rm);
    K.col(c) = (rp.f - rm.f) / (2 * h);
  }
  return K;
}

/// The element stretched by U from rest (one increment), then turned rigidly by 90 degrees about
/// `axis` in 10 increments: x = R(t) U X. first: the result after the stretch; returns the end.
inline Hex8Result hex8_stretch_then_rotate(const Hex8Reference& ref, const Hex8Settings& set,
                                           const YarnParams& mat, const Eigen::Matrix3d& U,
                                           const Eigen::Vector3d& axis, Hex8Result& first) {
  auto affine = [&](const Eigen::Matrix3d& A) -> Nodes8 { return A * ref.X - ref.X; };
  std::array<YarnPointState, 8> s{};
  Hex8Result r;
  Nodes8 u = affine(U);
  hex8_evaluate(ref, set, mat, Nodes8::Zero(), u, s.data(), false, r);
  first = r;
  s = r.state;
  for (int n = 1; n <= 10; ++n) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2 * n / 10, axis).toRotationMatrix();
    const Nodes8 u1 = affine(R * U);
    hex8_evaluate(ref, set, mat, u, u1, s.data(), false, r);
    s = r.state;
    u = u1;
  }
  return r;
}

}  // namespace wovenform::meso::test
