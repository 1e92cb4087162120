#pragma once
/// Shared pieces of the woven-cell elements (paper eqs. 2.2-2.7, FORMULATION.md section 1).
/// At a sampling point the yarn directions are G1 = sum_k c1_k x_k, G2 = sum_k c2_k x_k, scaled so
/// that |G| = l/l0 (the yarn stretch). Internal virtual work per point:
///   w1 T11 d|G1| + w2 T22 d|G2| + wc C dgamma,
/// with w1 = A/p1 (warp yarn length represented, mm), w2 = A/p2, wc = A/(p1 p2) (cells) and
/// gamma = theta0 - angle(G1, G2). Strains are logarithmic: e = ln|G|.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>

#include "common/lanes.hpp"
#include "common/tension_potential.hpp"

namespace wovenform::macro {

/// |(l - 1)/(l + 1)| up to which yarn_log_series is used (truncation < 1e-14 there).
inline constexpr double yarn_log_series_limit = 0.12;
/// 2 atanh(s) = ln((1 + s)/(1 - s)) by its series to s^13, for |s| <= yarn_log_series_limit.
template <class R>
inline R yarn_log_series(R s) {
  const R s2 = s * s;
  return 2.0 * s *
         (1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 / 13))))));
}
/// ln(l) accurate to ~1e-12 relative for the stretches fabrics see; std::log elsewhere.
inline double yarn_log(double l) {
  const double s = (l - 1.0) / (l + 1.0);
  return std::abs(s) > yarn_log_series_limit ? std::log(l) : yarn_log_series(s);
}

/// asin(x) on [-1, 1] to 4.3e-16 relative (2.3e-16 absolute), branch-free so that it runs on
/// Lanes (R = double or Lanes): asin(x) = x + x z P(z) with z = x^2 for |x| <= 1/2, and
/// asin(x) = pi/2 - 2 asin(sqrt((1 - x)/2)) above. P is the degree-11 Chebyshev interpolant of
/// (asin(sqrt z)/sqrt z - 1)/z on [0, 1/4], computed in exact arithmetic from the Taylor series by
/// macro/elements/yarn_asin_fit.py, which also checks it against math.asin on 200 001 points.
template <class R>
inline R yarn_asin(R x) {
  const R t = lane_abs(x);
  const auto big = t > 0.5;
  const R z = lane_select(big, 0.5 * (1.0 - t), t * t);
  const R r = lane_select(big, lane_sqrt(z), t);
  R p = 0.028169218060881414 * z - 0.01074905033969781;
  p = p * z + 0.016035514349148825;
  p = p * z + 0.007802949477353317;
  p = p * z + 0.011875494382636922;
  p = p * z + 0.013929652902326633;
  p = p * z + 0.017355259955786323;
  p = p * z + 0.02237204763174451;
  p = p * z + 0.03038194736709848;
  p = p * z + 0.044642857103423646;
  p = p * z + 0.07500000000020764;
  p = p * z + 0.1666666666666665;
  const R q = r + r * z * p;
  const R a = lane_select(big, 0.5 * std::numbers::pi - 2.0 * q, q);
  return lane_copysign(a, x);
}

/// The material laws at R = double or Lanes: a law that is written for both (a template on the
/// number type) runs on the lanes at once, a law for doubles only (the tables) lane by lane.
template <class Law, class R>
inline R law_t11(const Law& t, R e1, R e2) {
  if constexpr (requires { { t.t11(e1, e2) } -> std::same_as<R>; }) return t.t11(e1, e2);
  else return lane_apply([&](double a, double b) { return t.t11(a, b); }, e1, e2);
}
template <class Law, class R>
inline R law_t22(const Law& t, R e1, R e2) {
  if constexpr (requires { { t.t22(e1, e2) } -> std::same_as<R>; }) return t.t22(e1, e2);
  else return lane_apply([&](double a, double b) { return t.t22(a, b); }, e1, e2);
}
/// Both tensions; a law that has tensions(e1, e2, il1, il2) (il the inverse stretches) gives them
/// at once.
template <class Law, class R>
inline common::TensionPair<R> law_tensions(const Law& t, R e1, R e2, R il1, R il2) {
  if constexpr (requires { t.tensions(e1, e2, il1, il2); }) return t.tensions(e1, e2, il1, il2);
  else return {law_t11(t, e1, e2), law_t22(t, e1, e2)};
}
template <class Law, class R>
inline R law_shear(const Law& c, R g) {
  if constexpr (requires { { c(g) } -> std::same_as<R>; }) return c(g);
  else return lane_apply([&](double a, double) { return c(a); }, g, g);
}

struct Vec3 {
  double x, y, z;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

/// State of a sampling point (or element mean) for output; R = Lanes for a batch of elements.
template <class R>
struct PointState {
  R e11{}, e22{}, gamma{}, t11{}, t22{};
};
using WovenPointState = PointState<double>;

/// The force coefficients of one sampling point (R = double, or Lanes for a batch): with unit
/// yarn directions u1, u2 and cs = u1 . u2 their cosine, the point's force vectors are
/// A = a1 u1 + b1 u2 (on the warp vector G1) and B = a2 u2 + b2 u1 (on G2), and node k receives
/// c1_k A + c2_k B. il1, il2 inverse stretches, e1, e2 log strains.
template <class R>
struct PointForce {
  R a1, b1, a2, b2;
  PointState<R> state;
};
template <class R, class Tension, class Shear>
inline PointForce<R> woven_point(R cos_u1_u2, R il1, R e1, R il2, R e2, R w1, R w2, R wc, R theta0,
                                 const Tension& tension, const Shear& shear) {
  const R cs = lane_clamp(cos_u1_u2, -1.0, 1.0);
  const R isn = 1.0 / lane_sqrt(lane_max(1.0 - cs * cs, 1e-24));
  // theta = acos(cs) = pi/2 - asin(cs)
  const R gamma = theta0 - 0.5 * std::numbers::pi + yarn_asin(cs);
  const common::TensionPair<R> tt = law_tensions(tension, e1, e2, il1, il2);
  const R t11 = tt.t11, t22 = tt.t22;
  const R cc = wc * law_shear(shear, gamma) * isn;
  const R b1 = cc * il1, b2 = cc * il2;
  return {w1 * t11 - b1 * cs, b1, w2 * t22 - b2 * cs, b2, {e1, e2, gamma, t11, t22}};
}

}  // namespace wovenform::macro
