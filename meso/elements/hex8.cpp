#include "meso/elements/hex8.hpp"

#include <unsupported/Eigen/AutoDiff>
#include <array>
#include <cmath>
#include <stdexcept>

#include "common/errors.hpp"

namespace wovenform::meso {
namespace {
using detail::cofactor3;
using detail::det3;
template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <class T>
using M38 = Eigen::Matrix<T, 3, 8>;
using AD = Eigen::AutoDiffScalar<Vec24>;

/// Natural coordinates of the nodes, VTK order.
constexpr double node_xi[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                  {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

/// dN_a/dxi_j at a point, as 3x8.
Nodes8 shape_gradients(const double xi[3]) {
  Nodes8 G;
  for (int a = 0; a < 8; ++a) {
    const double* n = node_xi[a];
    const double f0 = 1 + n[0] * xi[0], f1 = 1 + n[1] * xi[1], f2 = 1 + n[2] * xi[2];
    G(0, a) = 0.125 * n[0] * f1 * f2;
    G(1, a) = 0.125 * n[1] * f0 * f2;
    G(2, a) = 0.125 * n[2] * f0 * f1;
  }
  return G;
}

struct GaussTable {
  std::array<Nodes8, 8> dNdxi;
  GaussTable() {
    const double g = 1.0 / std::sqrt(3.0);
    for (int p = 0; p < 8; ++p) {
      const double xi[3] = {node_xi[p][0] * g, node_xi[p][1] * g, node_xi[p][2] * g};
      dNdxi[p] = shape_gradients(xi);
    }
  }
};
const GaussTable& gauss() {
  static const GaussTable table;
  return table;
}

/// dV/dx_a as 3x8 by 2x2x2 Gauss points (unit weights; exact, det J is a polynomial they
/// integrate exactly). The definition; the kernels use volume_gradient below.
M38<double> volume_gradient_gauss(const M38<double>& x) {
  M38<double> g = M38<double>::Zero();
  for (int p = 0; p < 8; ++p) {
    const M3<double> J = x * gauss().dNdxi[p].transpose();
    g += cofactor3<double>(J) * gauss().dNdxi[p];
  }
  return g;
}

/// The same in closed form (Flanagan and Belytschko 1981): 12 dV/dx_a is a sum over 9 pairs of
/// nodes b < c of +-(x_b x x_c) (the x component y_b z_c - y_c z_b is bilinear in the other two
/// coordinate rows; y and z follow by the cyclic permutations), here grouped by b: 4-5 cross
/// products per node, 198 multiplications for the 24 components against 1 296 for the 8 Gauss
/// points' Jacobians, cofactors and products. The signs were read from the Gauss-point
/// definition, and check_volume_gradient compares the two once per run.
template <class T>
M38<T> volume_gradient(const M38<T>& x) {
  using V = Eigen::Matrix<T, 3, 1>;
  // a x b inlined (Eigen's cross of expression arguments was left out of line in this file)
  auto c = [](const V& a, const V& b) __attribute__((always_inline)) -> V {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const V x0 = x.col(0), x1 = x.col(1), x2 = x.col(2), x3 = x.col(3), x4 = x.col(4),
          x5 = x.col(5), x6 = x.col(6), x7 = x.col(7);
  M38<T> g;
  g.col(0) = c(x1, x4 + x5 - x2 - x3) - c(x2, x3) - c(x3, x4 + x7) + c(x4, x7 - x5);
  g.col(1) = c(x0, x2 + x3 - x4 - x5) + c(x2, x5 + x6 - x3) - c(x4, x5) - c(x5, x6);
  g.col(2) = c(x0, x3 - x1) + c(x1, x3 - x5 - x6) + c(x3, x6 + x7) - c(x5, x6) - c(x6, x7);
  g.col(3) = c(x0, x4 + x7 - x1 - x2) - c(x1, x2) - c(x2, x6 + x7) + c(x4, x7) - c(x6, x7);
  g.col(4) = c(x0, x1 + x5 - x3 - x7) + c(x1, x5) - c(x3, x7) + c(x5, x6 + x7) + c(x6, x7);
  g.col(5) = c(x0, x1 - x4) + c(x1, x2 + x6 - x4) + c(x2, x6) - c(x4, x6 + x7) + c(x6, x7);
  g.col(6) = c(x1, x2 - x5) + c(x2, x3 + x7 - x5) + c(x3, x7) + c(x4, x5 - x7) - c(x5, x7);
  g.col(7) = c(x0, x4 - x3) + c(x2, x3 - x6) + c(x3, x4 - x6) + c(x4, x5 + x6) + c(x5, x6);
  return g / T(12.0);
}

/// The closed form against the definition on a distorted element (throws std::logic_error).
void check_volume_gradient() {
  M38<double> x;
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i)
      x(i, a) = 0.5 * (1 + node_xi[a][i]) * (1.0 + 0.3 * i) + 0.1 * std::sin(1.0 + 3 * a + i);
  const double d = (volume_gradient<double>(x) - volume_gradient_gauss(x)).cwiseAbs().maxCoeff();
  if (!(d < 1e-13)) throw std::logic_error("hex8: closed-form volume gradient off the definition");
}

/// The modes' history at n+1 (physical control).
struct HourglassUpdate {
  Eigen::Matrix<double, 3, 4> q = Eigen::Matrix<double, 3, 4>::Zero(), f = q;
  double work = 0;
};

/// The kernel, templated on the scalar of u_{n+1}.
template <class T>
void kernel(const Hex8Reference& ref, const Hex8Settings& set, const YarnParams& mat,
            const Nodes8& u_n, const M38<T>& u1, const YarnPointState* s_n, M38<T>& f,
            std::array<YarnUpdate<T>, 8>& upd, HourglassUpdate& hg, double& e_hg, double& dW) {
  const Nodes8 x_n = ref.X + u_n;
  const M38<T> x1 = ref.X.cast<T>() + u1;
  const M38<T> du = u1 - u_n.cast<T>();
  const M38<T> xh = T(0.5) * (x_n.cast<T>() + x1);
  f.setZero();
  e_hg = 0;
  dW = 0;
  if (set.integration == HexIntegration::uniform_strain) {
    const M38<T> gh = volume_gradient<T>(xh);
    const T Vh = (xh.cwiseProduct(gh)).sum() / T(3.0);  // Euler: V is cubic in x
    const M38<T> g1 = volume_gradient<T>(x1);
    const T V1 = (x1.cwiseProduct(g1)).sum() / T(3.0);
    if (!(scalar_value(Vh) > 0) || !(scalar_value(V1) > 0))
      throw common::NumericalError("hex8: element volume <= 0 (inverted element)");
    const M3<T> L = du * gh.transpose() / Vh;  // grad_{x_{n+1/2}} du, mean over the element
    const Eigen::Matrix3d F_n = x_n * ref.B0.transpose();
    const M3<T> F1 = x1 * ref.B0.transpose().cast<T>();
    upd[0] = yarn_update<T>(mat, set.frame, ref.E0, F_n, F1, L, s_n[0]);
    f = upd[0].sigma * g1;  // f_a = sigma . dV/dx_a
    const double E_hg = set.hourglass_modulus >= 0 ? set.hourglass_modulus : 1e-3 * mat.E1;
    if (set.hourglass == HourglassControl::physical) {
      // q(j, alpha) = e_j^0 . (R^T x - X) gamma_alpha; Q_{n+1} = Q_n + K (q_{n+1} - q_n) with K
      // from the tangent at the converged state; f = R E0 Q gamma^T.
      const M3<T> R = detail::polar_rotation<T>(F1);
      const Eigen::Matrix<T, 3, 4> q = ref.E0.transpose().cast<T>() *
                                       (R.transpose() * x1 - ref.X.cast<T>()) * ref.gamma.cast<T>();
      const auto K = physical_hourglass_stiffness(ref, yarn_tangent_moduli(mat, s_n[0].eps_k));
      Eigen::Matrix<T, 3, 4> Q = s_n[0].hg_f.cast<T>();
      for (int a = 0; a < 4; ++a) Q.col(a) += K[a].cast<T>() * (q.col(a) - s_n[0].hg_q.col(a).cast<T>());
      f += R * ref.E0.cast<T>() * Q * ref.gamma.transpose().cast<T>();
      for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 4; ++a) {
          hg.q(i, a) = scalar_value(q(i, a));
          hg.f(i, a) = scalar_value(Q(i, a));
        }
      hg.work = s_n[0].hg_work + 0.5 * ((s_n[0].hg_f + hg.f).cwiseProduct(hg.q - s_n[0].hg_q)).sum();
      e_hg = hg.work;
    } else if (E_hg > 0) {
      // Corotational hourglass: q_alpha = (R^T x - X) gamma_alpha, E = k/2 sum |q|^2.
      const double k = E_hg * ref.hourglass_stiffness;
      const M3<T> R = detail::polar_rotation<T>(F1);
      const Eigen::Matrix<T, 3, 4> q =
          (R.transpose() * x1 - ref.X.cast<T>()) * ref.gamma.cast<T>();
      f += T(k) * R * q * ref.gamma.transpose().cast<T>();
      for (int i = 0; i < 3; ++i)
        for (int a = 0; a < 4; ++a) e_hg += 0.5 * k * scalar_value(q(i, a)) * scalar_value(q(i, a));
    }
    const M3<T> de = upd[0].eps_k - s_n[0].eps_k.cast<T>();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        dW += scalar_value(Vh) * 0.5 * (s_n[0].sigma_k(i, j) + scalar_value(upd[0].sigma_k(i, j))) *
              scalar_value(de(i, j));
  } else {
    // In the reference configuration: J = F J0 at each point, so grad_{x_h} du = (F1 - F_n)
    // F_h^-1 and cof(J1) dN/dxi = cof(F1) det(J0) dN/dX (unit weights): the force is the first
    // Piola stress sigma cof(F1) on the reference gradients. (F1 - F_n as du dN/dX: no cancellation.)
    for (int p = 0; p < 8; ++p) {
      const Nodes8& G = ref.dNdX[p];
      const Eigen::Matrix3d F_n = x_n * G.transpose();
      const M3<T> F1 = x1 * G.transpose().cast<T>();
      const M3<T> Fh = T(0.5) * (F_n.cast<T>() + F1);
      const T dh = det3<T>(Fh), d1 = det3<T>(F1);
      if (!(scalar_value(dh) > 0) || !(scalar_value(d1) > 0))
        throw common::NumericalError("hex8: det J <= 0 at a Gauss point (inverted element)");
      const M3<T> L = du * G.transpose().cast<T>() * (cofactor3<T>(Fh).transpose() / dh);
      upd[p] = yarn_update<T>(mat, set.frame, ref.E0, F_n, F1, L, s_n[p]);
      const M3<T> P = upd[p].sigma * cofactor3<T>(F1);
      f += P * (ref.detJ0[p] * G).cast<T>();
      const M3<T> de = upd[p].eps_k - s_n[p].eps_k.cast<T>();
      double w = 0;  // a diagnostic: values only (no derivatives in the tangent path)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          w += (s_n[p].sigma_k(i, j) + scalar_value(upd[p].sigma_k(i, j))) * scalar_value(de(i, j));
      dW += ref.detJ0[p] * scalar_value(dh) * 0.5 * w;
    }
  }
}

template <class T>
Eigen::Matrix3d value3(const M3<T>& A) {
  Eigen::Matrix3d v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v(i, j) = scalar_value(A(i, j));
  return v;
}

template <class T>
void store(const std::array<YarnUpdate<T>, 8>& upd, const HourglassUpdate& hg, int npts,
           Hex8Result& out) {
  for (int p = 0; p < npts; ++p) {
    out.state[p].sigma_k = value3(upd[p].sigma_k);
    out.state[p].eps_k = value3(upd[p].eps_k);
    out.state[p].Q = value3(upd[p].Q);
    out.sigma[p] = value3(upd[p].sigma);
    out.frame[p] = value3(upd[p].frame);
  }
  out.state[0].hg_q = hg.q;
  out.state[0].hg_f = hg.f;
  out.state[0].hg_work = hg.work;
}
}  // namespace

std::array<Eigen::Matrix3d, 4> physical_hourglass_stiffness(const Hex8Reference& ref,
                                                            const YarnModuli& m) {
  // Mode alpha's displacement q e_j h_alpha has the gradient e_j (x) sum_k c_k g_k (g_k = grad
  // xi_k in the material axes), with c_k the monomials of d h_alpha / d xi_k: orthogonal over the
  // element, mean square 1/3 (1/9 for xi eta zeta). The bending modes (alpha < 3 and material
  // axis j nearest a variable of alpha) keep their normal strain e_jj only: their shear is
  // parasitic (a quadratic field would cancel it). With S = V <c^2> sum_k g_k g_k^T, the energy
  // (1/2) int eps : C : eps gives
  //   K(j, l) = (Cn(j, l) + [j and l not bending] G_jl) S(j, l)                     (j != l)
  //   K(j, j) = Cn(j, j) S(j, j) + [j not bending] sum_{m != j} G_jm S(m, m)
  // (the definition, strain by strain, is in tests/meso/test_hex8_physical_hourglass.cpp).
  static constexpr int vars[4][3] = {{0, 1, -1}, {1, 2, -1}, {2, 0, -1}, {0, 1, 2}};
  auto shear = [&](int j, int l) { return m.G(3 - j - l); };  // G23, G13, G12 by the pair
  std::array<Eigen::Matrix3d, 4> K;
  for (int a = 0; a < 4; ++a) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int v = 0; v < 3 && vars[a][v] >= 0; ++v) {
      const Eigen::Vector3d g = ref.G_mat.col(vars[a][v]);
      S.noalias() += g * g.transpose();
    }
    S *= ref.volume * (a < 3 ? 1.0 / 3.0 : 1.0 / 9.0);
    bool full[3];
    for (int j = 0; j < 3; ++j) {
      const int nat = ref.natural_axis[j];
      full[j] = !(a < 3 && (nat == vars[a][0] || nat == vars[a][1]));
    }
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) {
        if (j != l) {
          K[a](j, l) = (m.Cn(j, l) + (full[j] && full[l] ? shear(j, l) : 0.0)) * S(j, l);
        } else {
          double sh = 0;
          if (full[j])
            for (int k = 0; k < 3; ++k)
              if (k != j) sh += shear(j, k) * S(k, k);
          K[a](j, j) = m.Cn(j, j) * S(j, j) + sh;
        }
      }
  }
  return K;
}

HourglassControl hourglass_control_from_string(const std::string& name) {
  if (name == "stiffness") return HourglassControl::stiffness;
  if (name == "physical") return HourglassControl::physical;
  throw common::InputError("hex8", "hourglass", "\"" + name + "\"", "\"stiffness\" or \"physical\"");
}
std::string to_string(HourglassControl control) {
  return control == HourglassControl::physical ? "physical" : "stiffness";
}

HexIntegration hex_integration_from_string(const std::string& name) {
  if (name == "uniform_strain") return HexIntegration::uniform_strain;
  if (name == "full") return HexIntegration::full;
  throw common::InputError("hex8", "integration", "\"" + name + "\"",
                           "\"uniform_strain\" or \"full\"");
}
std::string to_string(HexIntegration integration) {
  return integration == HexIntegration::full ? "full" : "uniform_strain";
}

Hex8Reference make_hex8_reference(const Nodes8& X, const Eigen::Vector3d& fibre,
                                  const Eigen::Vector3d& transverse) {
  Hex8Reference ref;
  ref.X = X;
  const Eigen::Vector3d e1 = fibre.normalized();
  Eigen::Vector3d e2 = transverse - transverse.dot(e1) * e1;
  if (!(fibre.norm() > 0) || !(e2.norm() > 1e-8))
    throw common::InputError("hex mesh", "hex_fibre_dir/hex_transverse", "a degenerate pair",
                             "a unit fibre direction and a transverse direction not parallel to it");
  e2.normalize();
  ref.E0.col(0) = e1;
  ref.E0.col(1) = e2;
  ref.E0.col(2) = e1.cross(e2);
  static const bool checked = (check_volume_gradient(), true);
  (void)checked;
  const Nodes8 g = volume_gradient<double>(X);
  ref.dNdX.resize(8);
  ref.detJ0.resize(8);
  ref.volume = X.cwiseProduct(g).sum() / 3.0;
  for (int p = 0; p < 8; ++p) {
    const Eigen::Matrix3d J = X * gauss().dNdxi[p].transpose();
    const double d = det3<double>(J);
    if (!(d > 0))
      throw common::InputError("hex mesh", "hexes", "an element with det J = " + std::to_string(d),
                               "positive Jacobians (VTK node order)");
    ref.dNdX[p] = cofactor3<double>(J) * gauss().dNdxi[p] / d;
    ref.detJ0[p] = d;
  }
  ref.B0 = g / ref.volume;
  // Hourglass base vectors xi*eta, eta*zeta, zeta*xi, xi*eta*zeta at the nodes, made orthogonal
  // to linear fields: gamma = (Gamma - B0^T X Gamma) / 8.
  for (int a = 0; a < 8; ++a) {
    const double* n = node_xi[a];
    ref.gamma(a, 0) = n[0] * n[1];
    ref.gamma(a, 1) = n[1] * n[2];
    ref.gamma(a, 2) = n[2] * n[0];
    ref.gamma(a, 3) = n[0] * n[1] * n[2];
  }
  const Eigen::Matrix<double, 8, 4> Gam = ref.gamma;
  ref.gamma = (Gam - ref.B0.transpose() * (X * Gam)) / 8.0;
  ref.hourglass_stiffness = g.squaredNorm() / ref.volume;
  // Centre gradients of the natural coordinates in the material axes, and which natural
  // direction each material axis follows (greedy on the direction cosines).
  {
    const double centre[3] = {0, 0, 0};
    const Eigen::Matrix3d J0 = X * shape_gradients(centre).transpose();
    ref.G_mat = ref.E0.transpose() * J0.inverse().transpose();
    Eigen::Matrix3d cosines;
    for (int k = 0; k < 3; ++k) cosines.col(k) = ref.G_mat.col(k).cwiseAbs() / ref.G_mat.col(k).norm();
    for (int n = 0; n < 3; ++n) {
      Eigen::Index j, k;
      cosines.maxCoeff(&j, &k);
      ref.natural_axis[j] = static_cast<int>(k);
      cosines.row(j).setConstant(-1);
      cosines.col(k).setConstant(-1);
    }
  }
  return ref;
}

void hex8_evaluate(const Hex8Reference& ref, const Hex8Settings& settings, const YarnParams& mat,
                   const Nodes8& u_n, const Nodes8& u_np1, const YarnPointState* state_n,
                   bool want_tangent, Hex8Result& out) {
  const int npts = hex8_points(settings.integration);
  if (want_tangent) {
    M38<AD> u1;
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) u1(i, a) = AD(u_np1(i, a), 24, 3 * a + i);
    M38<AD> f;
    std::array<YarnUpdate<AD>, 8> upd;
    HourglassUpdate hg;
    kernel<AD>(ref, settings, mat, u_n, u1, state_n, f, upd, hg, out.hourglass_energy,
               out.work_increment);
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) {
        out.f(3 * a + i) = f(i, a).value();
        out.K.row(3 * a + i) = f(i, a).derivatives().transpose();
      }
    store(upd, hg, npts, out);
  } else {
    M38<double> f;
    std::array<YarnUpdate<double>, 8> upd;
    HourglassUpdate hg;
    kernel<double>(ref, settings, mat, u_n, u_np1, state_n, f, upd, hg, out.hourglass_energy,
                   out.work_increment);
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) out.f(3 * a + i) = f(i, a);
    store(upd, hg, npts, out);
  }
}

}  // namespace wovenform::meso
