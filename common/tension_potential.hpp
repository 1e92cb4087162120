#pragma once
/// The tension tables as the gradient of one energy: psi(e1, e2) per reference area of fabric
/// [N mm / mm^2] with dpsi/de1 = T11 exp(e1) / p1 and dpsi/de2 = T22 exp(e2) / p2 (e log strains,
/// T per yarn, p the yarn spacings), so that T11 = p1 exp(-e1) dpsi/de1.
///
/// Why: a pair T11(e1, e2), T22(e1, e2) whose cross slopes dT11/de22 and dT22/de11 disagree (what
/// biaxial rays interpolated at fixed polar angle give) does work round a closed strain path; an
/// explicit net driven by it flutters and gains energy. Taken as the gradient of psi, the forces
/// are conservative by construction and the tangent is symmetric.
///
/// How: psi is a C1 bicubic Hermite function on the tables' grid (psi, dpsi/de1, dpsi/de2 and
/// d2psi/de1de2 at every node). The nodal data are the least-squares fit, over the grid area, of
/// its gradient to g = T exp(e) / p interpolated bilinearly and of its Hessian (weighted by the
/// cell size) to the symmetric part of the slopes of that g; the gradient at the state at rest,
/// when it is a node, is held to the tables' (0 for tables that start free of stress). The
/// Hessian term keeps the stiffness of psi at the tables' own where they are no potential. Outside
/// the grid psi is continued to first order from the boundary (the Hermite basis of each axis
/// extended by its tangent, which keeps the boundary's gradient and cross derivative), plus
/// k d^2 / 2 in the distance d past each side: k is the mean of d2psi/de2 along that side for
/// the `linear` policy (tensions go on linearly with the boundary's mean stiffness) and 0 for
/// `clamp` (dpsi/de held). psi stays C1 across the boundary and the corners, the tensions are
/// exactly its gradient everywhere, and no derivative of the patches above the second enters the
/// extension (a full Taylor continuation carries the third derivatives of the boundary patches,
/// which tables from few rays make wild).
/// Where g is the gradient of a function of the Hermite space (a tension that depends on its own
/// strain only, for one) both terms of the fit vanish: the tables come back exactly at the nodes,
/// g linear between them.
#include <algorithm>
#include <string>
#include <type_traits>
#include <vector>

#include "common/lanes.hpp"
#include "common/table2d.hpp"

namespace wovenform::common {

template <class R>
struct TensionPair {
  R t11, t22;  ///< per yarn [N]
};

class TensionPotential {
 public:
  TensionPotential() = default;
  /// t11, t22 on one grid with the same outside policies, p1, p2 > 0. Throws InputError naming
  /// `what` otherwise.
  TensionPotential(const Table2D& t11, const Table2D& t22, double p1, double p2,
                   const std::string& what = "tension tables");

  /// How far the potential's tensions are from the tables (sampled at the nodes, edge midpoints
  /// and cell centres, the tables interpolated bilinearly).
  struct Misfit {
    double rms_N = 0, max_N = 0;  ///< over both families
    double largest_tension_N = 0;  ///< of the tables, for a relative figure
    double max_at_e1 = 0, max_at_e2 = 0;  ///< where the largest difference is
  };
  const Misfit& misfit() const { return misfit_; }
  /// One line for summaries and table notes.
  std::string misfit_text() const;

  /// psi [N/mm] (per reference area) and its gradient.
  double energy(double e1, double e2) const;
  template <class R>
  TensionPair<R> gradient(R e1, R e2) const;
  /// T11 = p1 il1 dpsi/de1, T22 = p2 il2 dpsi/de2, with il = exp(-e) the inverse stretches
  /// (the element has them).
  template <class R>
  TensionPair<R> tensions(R e1, R e2, R il1, R il2) const {
    const TensionPair<R> g = gradient(e1, e2);
    return {p1_ * il1 * g.t11, p2_ * il2 * g.t22};
  }
  TensionPair<double> tensions(double e1, double e2) const;
  /// Gershgorin row bounds of the tension tangent [N per yarn]: max |dT11/de1| + |dT11/de2| and
  /// max |dT22/de2| + |dT22/de1|, sampled at quarter cells over the grid and one cell beyond it.
  double max_row_tangent_1() const { return max_row_1_; }
  double max_row_tangent_2() const { return max_row_2_; }
  /// Second derivatives of psi (for the tangent bounds and tests).
  struct Hessian {
    double xx, xy, yy;
  };
  Hessian hessian(double e1, double e2) const;
  /// Eigenvalues of the Hessian of psi at the state at rest [N/mm] (0, 0 when it is no node).
  /// The constructor refuses tables whose potential is not stable there (InputError).
  double rest_stiffness_min() const { return rest_stiffness_min_; }
  double rest_stiffness_max() const { return rest_stiffness_max_; }

 private:
  struct Node {
    double f, fx, fy, fxy;  ///< psi and its derivatives at a grid node
  };
  /// The four 1-D Hermite basis functions of one axis's cell at a point (value datum at the left
  /// node, derivative datum there, value and derivative data at the right node), their first and
  /// second derivatives in the strain, extended past the grid to first order: B = b + ds b',
  /// B' = b', B'' = 0 (ds the distance past the end in cells; inside ds = 0). Also the distance
  /// past the grid in strain and the curvature k of that side.
  template <class R>
  struct Axis {
    R v[4], d[4], dd[4];
    R past, k;
  };
  template <class R>
  static Axis<R> axis(R t, double h, double k_below, double k_above);
  /// Cell index and local coordinate of strain e on an axis: s = (e - e0)/h - cell, cell in
  /// [0, n - 2]. R = double (I = int) or Lanes (I = LaneMask).
  template <class R, class I>
  static void locate(R e, double e0, double h, int n, I& cell, R& s) {
    const R u = (e - e0) * (1.0 / h);
    if constexpr (std::is_same_v<R, double>) {
      cell = u > 0.0 ? std::min(static_cast<int>(u), n - 2) : 0;  // NaN -> 0
      s = u - cell;
    } else {
      const R zero{}, last = zero + (n - 2);
      R c = u > 0.0 ? u : zero;
      c = c < last ? c : last;
      cell = __builtin_convertvector(c, LaneMask);
      s = u - __builtin_convertvector(cell, Lanes);
    }
  }
  struct Full {
    double f, gx, gy, xx, xy, yy;
  };
  Full evaluate(double e1, double e2) const;  ///< psi, gradient and Hessian at one point
  /// The 16 coefficients C[a][b] of the cell (i, j): psi = sum C[a][b] X_a Y_b.
  void corner_data(int i, int j, double (&c)[4][4]) const {
    const Node* n = node_.data() + static_cast<std::size_t>(i) * ny_ + j;
    const Node* q[2][2] = {{n, n + 1}, {n + ny_, n + ny_ + 1}};  // [x end][y end]
    for (int p = 0; p < 2; ++p)
      for (int r = 0; r < 2; ++r) {
        c[2 * p][2 * r] = q[p][r]->f;
        c[2 * p + 1][2 * r] = q[p][r]->fx;
        c[2 * p][2 * r + 1] = q[p][r]->fy;
        c[2 * p + 1][2 * r + 1] = q[p][r]->fxy;
      }
  }

  double x0_ = 0, hx_ = 1, y0_ = 0, hy_ = 1;
  int nx_ = 0, ny_ = 0;
  double p1_ = 1, p2_ = 1;
  double kx_below_ = 0, kx_above_ = 0, ky_below_ = 0, ky_above_ = 0;  ///< curvatures past the sides
  std::vector<Node> node_;
  Misfit misfit_;
  double max_row_1_ = 0, max_row_2_ = 0;
  double rest_stiffness_min_ = 0, rest_stiffness_max_ = 0;
};

// ---- inline evaluation (the element kernel calls it on Lanes) -------------------------------

template <class R>
inline TensionPotential::Axis<R> TensionPotential::axis(R t, double h, double k_below, double k_above) {
  const R s = lane_clamp(t, 0.0, 1.0), ds = t - s;
  const R inside = lane_select(ds == 0.0, R{} + 1.0, R{});
  const R s2 = s * s, s3 = s2 * s;
  const R b[4] = {2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2};
  const R b1[4] = {6.0 * s2 - 6.0 * s, 3.0 * s2 - 4.0 * s + 1.0, 6.0 * s - 6.0 * s2, 3.0 * s2 - 2.0 * s};
  const R b2[4] = {12.0 * s - 6.0, 6.0 * s - 4.0, 6.0 - 12.0 * s, 6.0 * s - 2.0};
  const double scale[4] = {1.0, h, 1.0, h};  // derivative data are per unit strain
  Axis<R> a;
  for (int k = 0; k < 4; ++k) {
    a.v[k] = scale[k] * (b[k] + ds * b1[k]);
    a.d[k] = (scale[k] / h) * b1[k];
    a.dd[k] = (scale[k] / (h * h)) * (inside * b2[k]);
  }
  a.past = ds * h;
  a.k = lane_select(ds < 0.0, R{} + k_below, lane_select(ds > 0.0, R{} + k_above, R{}));
  return a;
}

template <class R>
inline TensionPair<R> TensionPotential::gradient(R e1, R e2) const {
  using I = std::conditional_t<std::is_same_v<R, double>, int, LaneMask>;
  I ci, cj;
  R s, t;
  locate(e1, x0_, hx_, nx_, ci, s);
  locate(e2, y0_, hy_, ny_, cj, t);
  const Axis<R> X = axis(s, hx_, kx_below_, kx_above_), Y = axis(t, hy_, ky_below_, ky_above_);
  R c[4][4]{};
  if constexpr (std::is_same_v<R, double>) {
    corner_data(ci, cj, c);
  } else {
    double cl[4][4];
    for (int l = 0; l < lane_count; ++l) {
      corner_data(static_cast<int>(ci[l]), static_cast<int>(cj[l]), cl);
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) c[a][b][l] = cl[a][b];
    }
  }
  R gx{}, gy{};
  for (int a = 0; a < 4; ++a) {
    R row{}, rowd{};
    for (int b = 0; b < 4; ++b) {
      row += c[a][b] * Y.v[b];
      rowd += c[a][b] * Y.d[b];
    }
    gx += X.d[a] * row;
    gy += X.v[a] * rowd;
  }
  return {gx + X.k * X.past, gy + Y.k * Y.past};
}

}  // namespace wovenform::common
