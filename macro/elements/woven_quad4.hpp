#pragma once
/// Four-node woven quadrilateral (paper eqs. 2.1-2.7). Edges follow the yarns: xi1 along warp,
/// xi2 along weft, node order (-1,-1), (1,-1), (1,1), (-1,1). Four sampling points (the
/// "crossovers") at (+-1/sqrt3, +-1/sqrt3): a warp yarn at xi2 is straight, G1 depends on xi2 only,
/// G2 on xi1 only, so an element needs two G1 (rows b) and two G2 (columns a).
#include <array>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

/// Reference data of one quadrilateral (R = double), or of a batch of four (R = Lanes, lane i =
/// element i), computed once. Yarn vectors j = 0, 1 are the warp rows b = 0, 1 (G1 at xi2_b),
/// j = 2, 3 the weft columns a = 0, 1 (G2 at xi1_a); sampling point p = 2a + b crosses warp row b
/// and weft column a.
template <class R>
struct QuadRefT {
  R c[4][4];    ///< [j][k]: N^k_,1(xi2_b) / |g1_0(xi2_b)| (j = b), N^k_,2(xi1_a) / |g2_0(xi1_a)| (j = 2 + a) [1/mm]
  R w1[4];      ///< [p] warp yarn length represented by the point [mm]
  R w2[4];      ///< [p] weft yarn length [mm]
  R wc[4];      ///< [p] number of cells
  R theta0[4];  ///< [p] reference angle between the yarns [rad]
  R area0;      ///< reference area [mm^2]
};
using QuadRef = QuadRefT<double>;
using QuadBatch = QuadRefT<Lanes>;

inline constexpr double quad_gauss = 0.57735026918962576451;  // 1/sqrt(3)

/// Throws InputError if the element is degenerate (zero-length edge, zero area).
QuadRef make_quad_ref(const std::array<Vec3, 4>& X, double warp_spacing_mm, double weft_spacing_mm);
/// The batch of elements r[0..count-1] (count <= 4); missing lanes copy the first element with
/// zero weights, so they produce no force.
QuadBatch make_quad_batch(const QuadRef* r, int count);

/// Internal nodal forces f[component][node] (gradient of the stored energy) of one element or a
/// batch at positions x[component][node]. Returns the mean of the four points' state.
template <class R, class Tension, class Shear>
inline PointState<R> quad_forces_lanes(const QuadRefT<R>& r, const R (&x)[3][4], const Tension& tension,
                                       const Shear& shear, R (&f)[3][4]) {
  // yarn vectors j: unit directions u, inverse stretches il, log strains e
  R u[3][4], l[4], il[4], e[4];
  for (int j = 0; j < 4; ++j)
    for (int d = 0; d < 3; ++d)
      u[d][j] = r.c[j][0] * x[d][0] + r.c[j][1] * x[d][1] + r.c[j][2] * x[d][2] + r.c[j][3] * x[d][3];
  bool far = false;
  for (int j = 0; j < 4; ++j) {
    l[j] = lane_sqrt(u[0][j] * u[0][j] + u[1][j] * u[1][j] + u[2][j] * u[2][j]);
    il[j] = 1.0 / l[j];
    for (int d = 0; d < 3; ++d) u[d][j] *= il[j];
    const R sl = (l[j] - 1.0) / (l[j] + 1.0);
    far = far || lane_any(lane_abs(sl) > yarn_log_series_limit);
    e[j] = yarn_log_series(sl);
  }
  if (far)  // a yarn beyond the series' range (rare): std::log for all
    for (int j = 0; j < 4; ++j) e[j] = lane_apply([](double v, double) { return yarn_log(v); }, l[j], l[j]);
  // sampling points p = 2a + b: warp vector jw = b, weft vector jf = 2 + a
  constexpr int jw[4] = {0, 1, 0, 1}, jf[4] = {2, 2, 3, 3};
  R F[3][4] = {};  // force vector of yarn vector j: node k receives c[j][k] F_j
  PointState<R> mean;
  for (int p = 0; p < 4; ++p) {
    const int i = jw[p], k = jf[p];
    const PointForce<R> pf = woven_point(u[0][i] * u[0][k] + u[1][i] * u[1][k] + u[2][i] * u[2][k], il[i], e[i],
                                         il[k], e[k], r.w1[p], r.w2[p], r.wc[p], r.theta0[p], tension, shear);
    for (int d = 0; d < 3; ++d) {
      F[d][i] += pf.a1 * u[d][i] + pf.b1 * u[d][k];
      F[d][k] += pf.a2 * u[d][k] + pf.b2 * u[d][i];
    }
    mean.e11 += 0.25 * pf.state.e11;
    mean.e22 += 0.25 * pf.state.e22;
    mean.gamma += 0.25 * pf.state.gamma;
    mean.t11 += 0.25 * pf.state.t11;
    mean.t22 += 0.25 * pf.state.t22;
  }
  for (int d = 0; d < 3; ++d)
    for (int n = 0; n < 4; ++n)
      f[d][n] = r.c[0][n] * F[d][0] + r.c[1][n] * F[d][1] + r.c[2][n] * F[d][2] + r.c[3][n] * F[d][3];
  return mean;
}

/// Internal nodal forces f (gradient of the stored energy) of one element at positions x.
/// Returns the mean of the four points' state.
template <class Tension, class Shear>
inline WovenPointState quad_forces(const QuadRef& r, const Vec3* x, const Tension& tension,
                                   const Shear& shear, Vec3* f) {
  const double xs[3][4] = {{x[0].x, x[1].x, x[2].x, x[3].x}, {x[0].y, x[1].y, x[2].y, x[3].y},
                           {x[0].z, x[1].z, x[2].z, x[3].z}};
  double fs[3][4];
  const WovenPointState s = quad_forces_lanes(r, xs, tension, shear, fs);
  for (int n = 0; n < 4; ++n) f[n] = {fs[0][n], fs[1][n], fs[2][n]};
  return s;
}

/// Forces of the batch of quadrilaterals quads[0..count-1] (node numbers into x): node k of
/// element i receives f[4 i + k]; state[i] is the element's mean state (state may be null).
template <class Tension, class Shear>
inline void quad_batch_forces(const QuadBatch& r, const std::array<int, 4>* quads, int count,
                              const Vec3* x, const Tension& tension, const Shear& shear, Vec3* f,
                              WovenPointState* state) {
  Lanes xs[3][4], fs[3][4];
  for (int i = 0; i < lane_count; ++i) {
    const std::array<int, 4>& q = quads[i < count ? i : 0];
    for (int k = 0; k < 4; ++k) {
      const Vec3& p = x[q[static_cast<std::size_t>(k)]];
      xs[0][k][i] = p.x;
      xs[1][k][i] = p.y;
      xs[2][k][i] = p.z;
    }
  }
  const PointState<Lanes> s = quad_forces_lanes(r, xs, tension, shear, fs);
  for (int i = 0; i < count; ++i) {
    for (int k = 0; k < 4; ++k) f[4 * i + k] = {fs[0][k][i], fs[1][k][i], fs[2][k][i]};
    if (state) state[i] = {s.e11[i], s.e22[i], s.gamma[i], s.t11[i], s.t22[i]};
  }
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
    for (int k = 0; k < 4; ++k) g = g + r.c[b][k] * x[k];
    l1[b] = norm(g);
    u1[b] = (1.0 / l1[b]) * g;
    e1[b] = std::max(yarn_log(l1[b]), 1e-7);
  }
  for (int a = 0; a < 2; ++a) {
    Vec3 g{0, 0, 0};
    for (int k = 0; k < 4; ++k) g = g + r.c[2 + a][k] * x[k];
    l2[a] = norm(g);
    u2[a] = (1.0 / l2[a]) * g;
    e2[a] = std::max(yarn_log(l2[a]), 1e-7);
  }
  double om1 = 0, om2 = 0, omg = 0, coupling = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      double s1 = 0, s2 = 0;
      for (int k = 0; k < 4; ++k) {
        s1 += r.c[b][k] * r.c[b][k] / m[k];
        s2 += r.c[2 + a][k] * r.c[2 + a][k] / m[k];
      }
      const double k1 = tension.dt11(e1[b], e2[a]) / l1[b];  // dT/dl = dT/de / l
      const double k2 = tension.dt22(e1[b], e2[a]) / l2[a];
      om1 += r.w1[2 * a + b] * k1 * s1;
      om2 += r.w2[2 * a + b] * k2 * s2;
      const double cs = dot(u1[b], u2[a]);
      const double sn2 = std::max(1.0 - cs * cs, 1e-12);
      const double gam = r.theta0[2 * a + b] - 0.5 * std::numbers::pi + yarn_asin(std::clamp(cs, -1.0, 1.0));
      omg += r.wc[2 * a + b] * shear.tangent(gam) * (s1 / (l1[b] * l1[b]) + s2 / (l2[a] * l2[a])) / sn2;
      coupling = std::max(coupling, std::abs(cs));
    }
  return std::max(om1, om2) + coupling * std::min(om1, om2) + omg;
}

}  // namespace wovenform::macro
