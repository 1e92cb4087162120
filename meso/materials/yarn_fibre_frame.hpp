#pragma once
/// Yarn law in a rotating frame (paper eqs. 3.1-3.8, FORMULATION.md §2). Stress measure: Cauchy
/// stress sigma [MPa]. Frame options: the fibre rotation Delta (3.3, the paper's law), the polar
/// rotation R (Green-Naghdi) or the integrated spin Q (Jaumann). Two transverse laws:
///  crushing: the paper's hypoelastic orthotropic law, transverse moduli from (3.1);
///  modes: the section's three deformation modes apart (Badel et al. 2008, Charmetant et al.
///    2011): compaction (area change of the section, stiffening as the fibres pack), distortion
///    of the section at constant area, longitudinal shear, each with its own modulus; the stress
///    is a function of the cumulated frame strain (an energy, hence no work in a closed cycle).
/// The update is templated on the scalar so that element tangents can be taken by forward
/// automatic differentiation (exact consistent tangent).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <type_traits>

#include "common/errors.hpp"

namespace wovenform::meso {

enum class YarnFrame { fibre, green_naghdi, jaumann };
enum class TransverseLaw { crushing, modes };
YarnFrame yarn_frame_from_string(const std::string& name);  ///< "fibre", "green_naghdi", "jaumann"
std::string to_string(YarnFrame frame);
TransverseLaw transverse_law_from_string(const std::string& name);  ///< "crushing", "modes"
std::string to_string(TransverseLaw law);

/// Material parameters (units MPa). 1 = fibre, 2 = across the yarn width, 3 = thickness.
struct YarnParams {
  double E1 = 1.1e5;        ///< fibre modulus [MPa]
  double E_eps = 10.0;      ///< initial transverse modulus E_epsilon of (3.1) [MPa]
  double E0_crush = 0.0;    ///< crushing coefficient E0 of (3.1) [MPa]
  double q = 1.0;           ///< exponent on the fibre strain in (3.1)
  double r = 2.0;           ///< exponent on the transverse strain in (3.1)
  double nu12 = 0.0, nu13 = 0.0, nu23 = 0.0;  ///< Poisson ratios (nu_ij: strain j per strain i)
  double G12 = 5.0, G13 = 5.0, G23 = 5.0;     ///< shear moduli [MPa]
  TransverseLaw transverse = TransverseLaw::crushing;
  /// modes law: compaction modulus K of the section at rest, dp = K d(eps22 + eps33) [MPa], and
  /// its stiffening exponent n, K = K_comp (Vf / Vf0)^n = K_comp exp(-n eps_A) while the section
  /// is compacted (eps_A = eps22 + eps33 < 0; Vf the fibre volume fraction at constant fibre
  /// length). Distortion modulus G23 (at constant area), longitudinal shear G12 = G13; E_eps,
  /// E0_crush, q, r and the Poisson ratios belong to the crushing law and must be left at rest.
  double K_comp = 5.0;
  double comp_exponent = 0.0;
  /// Throws InputError naming the parameter when a value is out of range.
  void validate() const;
};

/// History at one integration point (deal.II style: separate from the parameters).
struct YarnPointState {
  Eigen::Matrix3d sigma_k = Eigen::Matrix3d::Zero();  ///< stress in the frame components [MPa]
  Eigen::Matrix3d eps_k = Eigen::Matrix3d::Zero();    ///< cumulated frame strain (3.8) [-]
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();    ///< Jaumann rotation (unused otherwise)
  /// Physical hourglass control of the one-point element (meso/elements/hex8.hpp), held at its
  /// point: the modes' amplitudes in the material axes [mm], their generalized forces [N] and the
  /// work done on them [mJ]. Zero under the other controls.
  Eigen::Matrix<double, 3, 4> hg_q = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> hg_f = Eigen::Matrix<double, 3, 4>::Zero();
  double hg_work = 0;
};

/// Tangent moduli of the law at the frame strain e (frame components): the normal block Cn
/// (d s_ii / d e_jj, 3x3) and the shear moduli G = (G23, G13, G12), s_ij = 2 G e_ij.
struct YarnModuli {
  Eigen::Matrix3d Cn;
  Eigen::Vector3d G;
};
YarnModuli yarn_tangent_moduli(const YarnParams& p, const Eigen::Matrix3d& e);

/// Result of one update, in scalar T.
template <class T>
struct YarnUpdate {
  Eigen::Matrix<T, 3, 3> sigma;    ///< Cauchy stress at n+1, global components [MPa]
  Eigen::Matrix<T, 3, 3> sigma_k;  ///< frame components at n+1
  Eigen::Matrix<T, 3, 3> eps_k;    ///< cumulated frame strain at n+1
  Eigen::Matrix<T, 3, 3> Q;        ///< Jaumann rotation at n+1
  Eigen::Matrix<T, 3, 3> frame;    ///< columns: current constitutive axes kappa_i at n+1
};

/// Value of a scalar (double or an autodiff scalar).
inline double scalar_value(double x) { return x; }
template <class T>
double scalar_value(const T& x) {
  return x.value();
}

namespace detail {
template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

template <class T>
T det3(const M3<T>& A) {
  return A(0, 0) * (A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1)) -
         A(0, 1) * (A(1, 0) * A(2, 2) - A(1, 2) * A(2, 0)) +
         A(0, 2) * (A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0));
}
/// cof(A) = det(A) A^-T.
template <class T>
M3<T> cofactor3(const M3<T>& A) {
  M3<T> C;
  C(0, 0) = A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
  C(0, 1) = A(1, 2) * A(2, 0) - A(1, 0) * A(2, 2);
  C(0, 2) = A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0);
  C(1, 0) = A(0, 2) * A(2, 1) - A(0, 1) * A(2, 2);
  C(1, 1) = A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0);
  C(1, 2) = A(0, 1) * A(2, 0) - A(0, 0) * A(2, 1);
  C(2, 0) = A(0, 1) * A(1, 2) - A(0, 2) * A(1, 1);
  C(2, 1) = A(0, 2) * A(1, 0) - A(0, 0) * A(1, 2);
  C(2, 2) = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
  return C;
}
template <class T>
M3<T> inverse3(const M3<T>& A) {
  return cofactor3(A).transpose() / det3(A);
}

/// Polar rotation R of F = R U (Newton iteration R <- (zeta R + R^-T / zeta) / 2, Higham 1986;
/// the scaling zeta = |det R|^(-1/3) is used in the first iterations only).
template <class T>
M3<T> polar_rotation(const M3<T>& F) {
  M3<T> R = F;
  for (int it = 0; it < 14; ++it) {
    const M3<T> Rinv_t = inverse3<T>(R).transpose();
    const double zeta = it < 4 ? 1.0 / std::cbrt(std::abs(scalar_value(det3<T>(R)))) : 1.0;
    const M3<T> next = T(0.5) * (R * T(zeta) + Rinv_t * T(1.0 / zeta));
    // doubles stop once the iteration has settled to round-off (it converges quadratically:
    // 3-5 iterations for the stretches of a yarn); derivative types run all 14, so that the
    // derivatives have settled too
    if constexpr (std::is_same_v<T, double>) {
      const double change = (next - R).cwiseAbs().maxCoeff();
      R = next;
      if (it >= 1 && change < 1e-15) break;
    } else {
      R = next;
    }
  }
  return R;
}

/// Fibre frame (3.3): columns kappa_1..3 from F and the initial axes E0 (columns e_i^0).
template <class T>
M3<T> fibre_frame(const M3<T>& F, const Eigen::Matrix3d& E0) {
  using std::sqrt;
  const V3<T> a = F * E0.col(0).cast<T>();
  const V3<T> k1 = a / sqrt(a.dot(a));
  const T b1 = k1.dot(E0.col(0).cast<T>());
  const T b2 = k1.dot(E0.col(1).cast<T>());
  const T b3 = k1.dot(E0.col(2).cast<T>());
  if (!(scalar_value(b1) > -1.0 + 1e-10))
    throw common::NumericalError("yarn law: fibre reversed (b1 = -1), frame (3.3) undefined");
  const V3<T> s = E0.col(0).cast<T>() + k1;
  M3<T> K;
  K.col(0) = k1;
  K.col(1) = E0.col(1).cast<T>() - (b2 / (T(1.0) + b1)) * s;
  K.col(2) = E0.col(2).cast<T>() - (b3 / (T(1.0) + b1)) * s;
  return K;
}

/// Cayley rotation (I - W/2)^-1 (I + W/2) for a skew W.
template <class T>
M3<T> cayley(const M3<T>& W) {
  const M3<T> I = M3<T>::Identity();
  return inverse3<T>(I - T(0.5) * W) * (I + T(0.5) * W);
}

/// Transverse modulus of the crushing law (3.1). Rule for eps11 < 0: the fibre term is taken as
/// max(eps11, 0)^q, i.e. a compressed fibre does not stiffen the section.
/// x^e for x > 0; the exponents 1 and 2 (the paper's q and r) by multiplication.
template <class T>
T power(const T& x, double e) {
  using std::pow;
  if (e == 1.0) return x;
  if (e == 2.0) return T(x * x);
  return T(pow(x, e));
}

template <class T>
T crushing_modulus(const YarnParams& p, const T& eps11, const T& eps_tt) {
  using std::abs;
  if (p.E0_crush == 0.0 || !(scalar_value(eps11) > 0.0)) return T(p.E_eps) + T(0.0) * eps11;
  return T(p.E0_crush) * power<T>(eps11, p.q) * power<T>(abs(eps_tt) + T(1e-300), p.r) +
         T(p.E_eps);
}

/// Normal-stiffness block C_n (3x3) of the orthotropic law for transverse moduli E2, E3.
template <class T>
M3<T> normal_stiffness(const YarnParams& p, const T& E2, const T& E3) {
  if (p.nu12 == 0.0 && p.nu13 == 0.0 && p.nu23 == 0.0) {  // no Poisson coupling: diagonal
    M3<T> C = M3<T>::Zero();
    C(0, 0) = T(p.E1);
    C(1, 1) = E2;
    C(2, 2) = E3;
    return C;
  }
  M3<T> S;
  S(0, 0) = T(1.0 / p.E1);
  S(1, 1) = T(1.0) / E2;
  S(2, 2) = T(1.0) / E3;
  S(0, 1) = S(1, 0) = T(-p.nu12 / p.E1);
  S(0, 2) = S(2, 0) = T(-p.nu13 / p.E1);
  S(1, 2) = S(2, 1) = -T(p.nu23) / E2;
  return inverse3<T>(S);
}
/// modes law: frame stress from the cumulated frame strain e (total form):
///  s11 = E1 e11; s22, s33 = p(eA) +- G23 (e22 - e33); s23 = 2 G23 e23; s12, s13 = 2 G12 e12, 2 G13 e13
/// with p(eA) = K eA (eA >= 0 or n = 0), K (1 - exp(-n eA)) / n (eA < 0): the derivative of
/// modes_energy.
template <class T>
M3<T> modes_stress(const YarnParams& p, const M3<T>& e) {
  using std::exp;
  const T eA = e(1, 1) + e(2, 2);
  const bool stiffen = p.comp_exponent > 0 && scalar_value(eA) < 0;
  T pr;
  if (stiffen)
    pr = T(p.K_comp / p.comp_exponent) * (T(1.0) - exp(T(-p.comp_exponent) * eA));
  else
    pr = T(p.K_comp) * eA;
  const T dist = T(p.G23) * (e(1, 1) - e(2, 2));
  M3<T> s;
  s(0, 0) = T(p.E1) * e(0, 0);
  s(1, 1) = pr + dist;
  s(2, 2) = pr - dist;
  s(0, 1) = s(1, 0) = T(2.0 * p.G12) * e(0, 1);
  s(0, 2) = s(2, 0) = T(2.0 * p.G13) * e(0, 2);
  s(1, 2) = s(2, 1) = T(2.0 * p.G23) * e(1, 2);
  return s;
}
}  // namespace detail

/// modes law: strain energy per unit volume of the frame strain e [MPa = mJ/mm^3] (for tests):
/// E1 e11^2 / 2 + Phi(eA) + G23 ((e22 - e33)^2 / 2 + 2 e23^2) + 2 G12 e12^2 + 2 G13 e13^2,
/// Phi(eA) = K eA^2 / 2, or K (eA / n + (exp(-n eA) - 1) / n^2) when compacted with n > 0.
double modes_energy(const YarnParams& p, const Eigen::Matrix3d& e);

/// One incremental update n -> n+1 (eqs. 3.2-3.8, midpoint strain increment).
///  F_n, F_np1: deformation gradients at n and n+1; L: grad_{x_{n+1/2}} (u_{n+1} - u_n);
///  E0: initial axes e_i^0 as columns. Returns the Cauchy stress at n+1 and the new history.
template <class T>
YarnUpdate<T> yarn_update(const YarnParams& p, YarnFrame frame, const Eigen::Matrix3d& E0,
                          const Eigen::Matrix3d& F_n, const detail::M3<T>& F_np1,
                          const detail::M3<T>& L, const YarnPointState& s) {
  using namespace detail;
  const M3<T> F_h = T(0.5) * (F_n.cast<T>() + F_np1);
  M3<T> M_h, M_1;
  YarnUpdate<T> out;
  out.Q = s.Q.cast<T>();
  switch (frame) {
    case YarnFrame::fibre:
      M_h = fibre_frame<T>(F_h, E0);
      M_1 = fibre_frame<T>(F_np1, E0);
      break;
    case YarnFrame::green_naghdi:
      M_h = polar_rotation<T>(F_h) * E0.cast<T>();
      M_1 = polar_rotation<T>(F_np1) * E0.cast<T>();
      break;
    case YarnFrame::jaumann: {
      const M3<T> W = T(0.5) * (L - L.transpose());
      const M3<T> Qn = s.Q.cast<T>();
      M_h = cayley<T>(T(0.5) * W) * Qn * E0.cast<T>();
      out.Q = cayley<T>(W) * Qn;
      M_1 = out.Q * E0.cast<T>();
      break;
    }
  }
  const M3<T> D = T(0.5) * (L + L.transpose());
  const M3<T> de = M_h.transpose() * D * M_h;  // [delta eps]_kappa
  out.eps_k = s.eps_k.cast<T>() + de;
  out.frame = M_1;
  if (p.transverse == TransverseLaw::modes) {
    out.sigma_k = modes_stress<T>(p, out.eps_k);
    out.sigma = M_1 * out.sigma_k * M_1.transpose();
    return out;
  }
  const T E2 = crushing_modulus<T>(p, out.eps_k(0, 0), out.eps_k(1, 1));  // (3.1), tau = 2
  const T E3 = crushing_modulus<T>(p, out.eps_k(0, 0), out.eps_k(2, 2));  // (3.1), tau = 3
  const M3<T> Cn = normal_stiffness<T>(p, E2, E3);
  const V3<T> dn = V3<T>(de(0, 0), de(1, 1), de(2, 2));
  const V3<T> ds = Cn * dn;
  M3<T> dsig;
  dsig(0, 0) = ds(0);
  dsig(1, 1) = ds(1);
  dsig(2, 2) = ds(2);
  dsig(0, 1) = dsig(1, 0) = T(2.0 * p.G12) * de(0, 1);
  dsig(0, 2) = dsig(2, 0) = T(2.0 * p.G13) * de(0, 2);
  dsig(1, 2) = dsig(2, 1) = T(2.0 * p.G23) * de(1, 2);
  out.sigma_k = s.sigma_k.cast<T>() + dsig;
  out.frame = M_1;
  out.sigma = M_1 * out.sigma_k * M_1.transpose();
  return out;
}

}  // namespace wovenform::meso
