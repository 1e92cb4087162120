#pragma once
/// Four elements at once. `Lanes` is a vector of four doubles (the GCC/Clang vector extension:
/// one AVX register when the build targets AVX, two SSE2 registers otherwise); lane i belongs to
/// element i of a batch. The functions below have the same names for a plain double, so one
/// kernel source (a template on the number type R) serves a single element and a batch.
#include <cmath>

namespace wovenform {

using Lanes = double __attribute__((vector_size(32)));
using LaneMask = long __attribute__((vector_size(32)));  ///< -1 (true) or 0 per lane
inline constexpr int lane_count = 4;

inline double lane_sqrt(double v) { return std::sqrt(v); }
inline Lanes lane_sqrt(Lanes v) {
#ifdef __AVX__
  return __builtin_ia32_sqrtpd256(v);
#else
  return Lanes{std::sqrt(v[0]), std::sqrt(v[1]), std::sqrt(v[2]), std::sqrt(v[3])};
#endif
}
inline double lane_select(bool m, double a, double b) { return m ? a : b; }
inline Lanes lane_select(LaneMask m, Lanes a, Lanes b) { return m ? a : b; }
inline double lane_abs(double v) { return std::abs(v); }
inline Lanes lane_abs(Lanes v) { return v < 0.0 ? -v : v; }
/// std::clamp(v, lo, hi) and std::max(v, lo), lane by lane.
inline double lane_clamp(double v, double lo, double hi) { return v < lo ? lo : (hi < v ? hi : v); }
inline Lanes lane_clamp(Lanes v, double lo, double hi) {
  const Lanes L{lo, lo, lo, lo}, H{hi, hi, hi, hi};
  return v < L ? L : (H < v ? H : v);
}
inline double lane_max(double v, double lo) { return v < lo ? lo : v; }
inline Lanes lane_max(Lanes v, double lo) {
  const Lanes L{lo, lo, lo, lo};
  return v < L ? L : v;
}
/// |a| with the sign of s (s = -0 counts as positive, which is all the kernels need).
template <class R>
inline R lane_copysign(R a, R s) {
  return lane_select(s < 0.0, -a, a);
}
inline bool lane_any(bool m) { return m; }
inline bool lane_any(LaneMask m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }

/// f(a, b) lane by lane, for the material laws (scalar functions of scalar arguments).
template <class F>
inline double lane_apply(const F& f, double a, double b) {
  return f(a, b);
}
template <class F>
inline Lanes lane_apply(const F& f, Lanes a, Lanes b) {
  return Lanes{f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])};
}

}  // namespace wovenform
