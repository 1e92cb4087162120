#pragma once
/// Four-node woven quadrilateral (paper eqs. 2.1-2.7). Edges follow the yarns: xi1 along warp,
/// xi2 along weft, node order (-1,-1), (1,-1), (1,1), (-1,1). Four sampling points (the
/// "crossovers") at (+-1/sqrt3, +-1/sqrt3): a warp yarn at xi2 is straight, G1 depends on xi2 only,
/// G2 on xi1 only, so an element needs two G1 (rows b) and two G2 (columns a).
#include <array>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

/// Reference data of one quadrilateral, computed once.
struct QuadRef {
  double c1[2][4];      ///< N^k_,1(xi2_b) / |g1_0(xi2_b)|   [1/mm]
  double c2[2][4];      ///< N^k_,2(xi1_a) / |g2_0(xi1_a)|   [1/mm]
  double w1[2][2];      ///< [a][b] warp yarn length represented by the point [mm]
  double w2[2][2];      ///< weft yarn length [mm]
  double wc[2][2];      ///< number of cells
  double theta0[2][2];  ///< reference angle between the yarns [rad]
  double area0;         ///< reference area [mm^2]
};

inline constexpr double quad_gauss = 0.57735026918962576451;  // 1/sqrt(3)

/// Throws InputError if the element is degenerate (zero-length edge, zero area).
QuadRef make_quad_ref(const std::array<Vec3, 4>& X, double warp_spacing_mm, double weft_spacing_mm);

/// Internal nodal forces f (gradient of the stored energy) of one element at positions x.
/// Returns the mean of the four points' state.
template <class Tension, class Shear>
inline WovenPointState quad_forces(const QuadRef& r, const Vec3* x, const Tension& tension,
                                   const Shear& shear, Vec3* f) {
  Vec3 u1[2], u2[2];
  double il1[2], il2[2], e1[2], e2[2];
  for (int b = 0; b < 2; ++b) {
    Vec3 g{0, 0, 0};
    for (int k = 0; k < 4; ++k) g = g + r.c1[b][k] * x[k];
    const double l = norm(g);
    il1[b] = 1.0 / l;
    u1[b] = il1[b] * g;
    e1[b] = yarn_log(l);
  }
  for (int a = 0; a < 2; ++a) {
    Vec3 g{0, 0, 0};
    for (int k = 0; k < 4; ++k) g = g + r.c2[a][k] * x[k];
    const double l = norm(g);
    il2[a] = 1.0 / l;
    u2[a] = il2[a] * g;
    e2[a] = yarn_log(l);
  }
  Vec3 A[2] = {{0, 0, 0}, {0, 0, 0}}, B[2] = {{0, 0, 0}, {0, 0, 0}};  // A per row b, B per column a
  WovenPointState mean;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      Vec3 Aab, Bab;
      const WovenPointState s = woven_point(u1[b], il1[b], e1[b], u2[a], il2[a], e2[a], r.w1[a][b],
                                            r.w2[a][b], r.wc[a][b], r.theta0[a][b], tension, shear,
                                            Aab, Bab);
      A[b] = A[b] + Aab;
      B[a] = B[a] + Bab;
      mean.e11 += 0.25 * s.e11;
      mean.e22 += 0.25 * s.e22;
      mean.gamma += 0.25 * s.gamma;
      mean.t11 += 0.25 * s.t11;
      mean.t22 += 0.25 * s.t22;
    }
  for (int k = 0; k < 4; ++k)
    f[k] = r.c1[0][k] * A[0] + r.c1[1][k] * A[1] + r.c2[0][k] * B[0] + r.c2[1][k] * B[1];
  return mean;
}

/// Upper estimate of the element's highest squared frequency [1/s^2] with nodal masses m[k],
/// from the current tension tangents (taken at max(e, 0+) so compression does not hide them)
/// and the shear tangent.
template <class Tension, class Shear>
inline double quad_omega2(const QuadRef& r, const Vec3* x, const double* m, const Tension& tension,
                          const Shear& shear) {
  double l1[2], l2[2], e1[2], e2[2];
  Vec3 u1[2], u2[2];
  for (int b = 0; b < 2; ++b) {
    Vec3 g{0, 0, 0};
    for (int k = 0; k < 4; ++k) g = g + r.c1[b][k] * x[k];
    l1[b] = norm(g);
    u1[b] = (1.0 / l1[b]) * g;
    e1[b] = std::max(yarn_log(l1[b]), 1e-7);
  }
  for (int a = 0; a < 2; ++a) {
    Vec3 g{0, 0, 0};
    for (int k = 0; k < 4; ++k) g = g + r.c2[a][k] * x[k];
    l2[a] = norm(g);
    u2[a] = (1.0 / l2[a]) * g;
    e2[a] = std::max(yarn_log(l2[a]), 1e-7);
  }
  double om1 = 0, om2 = 0, omg = 0, coupling = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      double s1 = 0, s2 = 0;
      for (int k = 0; k < 4; ++k) {
        s1 += r.c1[b][k] * r.c1[b][k] / m[k];
        s2 += r.c2[a][k] * r.c2[a][k] / m[k];
      }
      const double k1 = tension.dt11(e1[b], e2[a]) / l1[b];  // dT/dl = dT/de / l
      const double k2 = tension.dt22(e1[b], e2[a]) / l2[a];
      om1 += r.w1[a][b] * k1 * s1;
      om2 += r.w2[a][b] * k2 * s2;
      const double cs = dot(u1[b], u2[a]);
      const double sn2 = std::max(1.0 - cs * cs, 1e-12);
      const double gam = r.theta0[a][b] - 0.5 * std::numbers::pi + std::asin(std::clamp(cs, -1.0, 1.0));
      omg += r.wc[a][b] * shear.tangent(gam) * (s1 / (l1[b] * l1[b]) + s2 / (l2[a] * l2[a])) / sn2;
      coupling = std::max(coupling, std::abs(cs));
    }
  return std::max(om1, om2) + coupling * std::min(om1, om2) + omg;
}

}  // namespace wovenform::macro
