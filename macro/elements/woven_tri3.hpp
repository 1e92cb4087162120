#pragma once
/// Three-node woven triangle: linear interpolation, the yarn directions d1 (warp), d2 (weft) are
/// carried as material directions, so the triangle need not follow the yarns (it fills the blank
/// where a yarn-aligned quadrilateral does not fit). One sampling point: G_a = F d_a.
#include <array>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

struct TriRef {
  double c1[3];   ///< grad N_k . d1 [1/mm]
  double c2[3];   ///< grad N_k . d2 [1/mm]
  double w1, w2, wc, theta0, area0;
};

/// d1, d2: unit warp and weft directions in the element's plane. Throws InputError if degenerate.
TriRef make_tri_ref(const std::array<Vec3, 3>& X, Vec3 d1, Vec3 d2, double warp_spacing_mm,
                    double weft_spacing_mm);

template <class Tension, class Shear>
inline WovenPointState tri_forces(const TriRef& r, const Vec3* x, const Tension& tension,
                                  const Shear& shear, Vec3* f) {
  Vec3 g1 = r.c1[0] * x[0] + r.c1[1] * x[1] + r.c1[2] * x[2];
  Vec3 g2 = r.c2[0] * x[0] + r.c2[1] * x[1] + r.c2[2] * x[2];
  const double l1 = norm(g1), l2 = norm(g2);
  const double il1 = 1.0 / l1, il2 = 1.0 / l2;
  const Vec3 u1 = il1 * g1, u2 = il2 * g2;
  const PointForce<double> p = woven_point(dot(u1, u2), il1, yarn_log(l1), il2, yarn_log(l2), r.w1, r.w2,
                                           r.wc, r.theta0, tension, shear);
  const Vec3 A = p.a1 * u1 + p.b1 * u2, B = p.a2 * u2 + p.b2 * u1;
  for (int k = 0; k < 3; ++k) f[k] = r.c1[k] * A + r.c2[k] * B;
  return p.state;
}

template <class Tension, class Shear>
inline double tri_omega2(const TriRef& r, const Vec3* x, const double* m, const Tension& tension,
                         const Shear& shear) {
  Vec3 g1 = r.c1[0] * x[0] + r.c1[1] * x[1] + r.c1[2] * x[2];
  Vec3 g2 = r.c2[0] * x[0] + r.c2[1] * x[1] + r.c2[2] * x[2];
  const double l1 = norm(g1), l2 = norm(g2);
  const double e1 = std::max(yarn_log(l1), 1e-7), e2 = std::max(yarn_log(l2), 1e-7);
  double s1 = 0, s2 = 0;
  for (int k = 0; k < 3; ++k) {
    s1 += r.c1[k] * r.c1[k] / m[k];
    s2 += r.c2[k] * r.c2[k] / m[k];
  }
  const double om1 = r.w1 * tension.dt11(e1, e2) / l1 * s1;
  const double om2 = r.w2 * tension.dt22(e1, e2) / l2 * s2;
  const double cs = dot(g1, g2) / (l1 * l2);
  const double sn2 = std::max(1.0 - cs * cs, 1e-12);
  const double gam = r.theta0 - 0.5 * std::numbers::pi + yarn_asin(std::clamp(cs, -1.0, 1.0));
  const double omg = r.wc * shear.tangent(gam) * (s1 / (l1 * l1) + s2 / (l2 * l2)) / sn2;
  return std::max(om1, om2) + std::abs(cs) * std::min(om1, om2) + omg;
}

}  // namespace wovenform::macro
