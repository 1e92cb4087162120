#pragma once
/// Shared pieces of the woven-cell elements (paper eqs. 2.2-2.7, FORMULATION.md section 1).
/// At a sampling point the yarn directions are G1 = sum_k c1_k x_k, G2 = sum_k c2_k x_k, scaled so
/// that |G| = l/l0 (the yarn stretch). Internal virtual work per point:
///   w1 T11 d|G1| + w2 T22 d|G2| + wc C dgamma,
/// with w1 = A/p1 (warp yarn length represented, mm), w2 = A/p2, wc = A/(p1 p2) (cells) and
/// gamma = theta0 - angle(G1, G2). Strains are logarithmic: e = ln|G|.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace wovenform::macro {

/// ln(l) accurate to ~1e-12 relative for the stretches fabrics see; std::log elsewhere.
inline double yarn_log(double l) {
  const double s = (l - 1.0) / (l + 1.0);
  if (std::abs(s) > 0.12) return std::log(l);
  const double s2 = s * s;
  // 2 atanh(s) = 2 (s + s^3/3 + ... + s^13/13); |s| <= 0.12: truncation < 1e-14
  return 2.0 * s *
         (1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 / 13))))));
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

/// State of a sampling point (or element mean) for output.
struct WovenPointState {
  double e11 = 0, e22 = 0, gamma = 0, t11 = 0, t22 = 0;
};

/// The two force vectors of one sampling point: node k receives c1_k * A + c2_k * B.
/// Returns the point state. u1, u2 unit yarn directions, l1, l2 stretches.
template <class Tension, class Shear>
inline WovenPointState woven_point(Vec3 u1, double inv_l1, double e1, Vec3 u2, double inv_l2, double e2,
                                   double w1, double w2, double wc, double theta0,
                                   const Tension& tension, const Shear& shear, Vec3& A, Vec3& B) {
  const double cs = std::clamp(dot(u1, u2), -1.0, 1.0);
  const double inv_sn = 1.0 / std::sqrt(std::max(1.0 - cs * cs, 1e-24));
  // theta = acos(cs) = pi/2 - asin(cs)
  const double gamma = theta0 - 0.5 * std::numbers::pi + std::asin(cs);
  const double T11 = tension.t11(e1, e2), T22 = tension.t22(e1, e2);
  const double cc = wc * shear(gamma) * inv_sn;
  const double b1 = cc * inv_l1, b2 = cc * inv_l2;
  const double a1 = w1 * T11 - b1 * cs, a2 = w2 * T22 - b2 * cs;
  A = a1 * u1 + b1 * u2;
  B = a2 * u2 + b2 * u1;
  return {e1, e2, gamma, T11, T22};
}

}  // namespace wovenform::macro
