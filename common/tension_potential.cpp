#include "common/tension_potential.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <sstream>

#include "common/errors.hpp"

namespace wovenform::common {

namespace {
bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max({1.0, std::abs(a), std::abs(b)}); }
}  // namespace

TensionPotential::TensionPotential(const Table2D& t11, const Table2D& t22, double p1, double p2,
                                   const std::string& what)
    : x0_(t11.x0()), hx_(t11.dx()), y0_(t11.y0()), hy_(t11.dy()), nx_(t11.nx()), ny_(t11.ny()),
      p1_(p1), p2_(p2) {
  if (t22.nx() != nx_ || t22.ny() != ny_ || !same(t22.x0(), x0_) || !same(t22.dx(), hx_) ||
      !same(t22.y0(), y0_) || !same(t22.dy(), hy_))
    throw InputError(what + ": T11 and T22 are on different grids, expected one (eps_warp, eps_weft) "
                            "grid for both to build their potential");
  if (t11.below() != t22.below() || t11.above() != t22.above())
    throw InputError(what + ": T11 and T22 have different outside policies, expected the same");
  if (!(p1 > 0) || !(p2 > 0))
    throw InputError(what + ": yarn spacings " + to_string_g(p1) + ", " + to_string_g(p2) +
                     " mm, expected > 0");
  const int nx = nx_, ny = ny_, n = nx * ny;
  auto id = [ny](int i, int j) { return i * ny + j; };
  // dpsi/de per area from the tables at the nodes
  std::vector<double> g1(n), g2(n);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      g1[id(i, j)] = t11.at(i, j) * std::exp(x0_ + i * hx_) / p1;
      g2[id(i, j)] = t22.at(i, j) * std::exp(y0_ + j * hy_) / p2;
    }
  // psi's nodal data (psi, dpsi/de1, dpsi/de2, d2psi/de1de2 at every node) by least squares over
  // the grid area: the gradient of psi against g interpolated bilinearly, and its Hessian (times
  // the cell size, so both terms weigh alike) against the symmetric part of the slopes of that g.
  // The Hessian term keeps the stiffness of psi at the tables' own where they are no potential
  // (a fit of the gradient alone oscillates from node to node on tables from two rays: 30 times
  // their stiffness; fixing the nodal gradients to the tables and fitting psi alone gave negative
  // stiffness at rest). Where g is a potential of the Hermite space both terms vanish together:
  // the fit gives it back exactly. The gradient at the state at rest (when it is a node) is held
  // to the tables' (0 for tables that start free of stress), and psi = 0 at node 0 fixes the
  // constant. 4-point Gauss rules per axis integrate the products exactly.
  const double gp[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                        0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
  const double gw[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461, 0.5 * 0.6521451548625461,
                        0.5 * 0.3478548451374538};
  const double ri = -x0_ / hx_, rj = -y0_ / hy_;
  const int rest = std::abs(ri - std::round(ri)) < 1e-9 && std::abs(rj - std::round(rj)) < 1e-9 &&
                           ri > -0.5 && ri < nx - 0.5 && rj > -0.5 && rj < ny - 0.5
                       ? id(static_cast<int>(std::round(ri)), static_cast<int>(std::round(rj)))
                       : -1;
  auto held = [&](int m, int comp) { return m == rest && (comp == 1 || comp == 2); };
  const int ndof = 4 * n;
  const double hh = hx_ * hy_;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(nx - 1) * (ny - 1) * 256 + 8);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(ndof);
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      // local (a, b): node (i + a/2, j + b/2), component (a odd: d/de1) + 2 (b odd: d/de2)
      int dof[16];
      bool fixed[16];
      double value[16];
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const int m = id(i + a / 2, j + b / 2), comp = a % 2 + 2 * (b % 2), k = 4 * a + b;
          dof[k] = 4 * m + comp;
          fixed[k] = held(m, comp);
          value[k] = comp == 1 ? g1[m] : (comp == 2 ? g2[m] : 0.0);
        }
      const int m00 = id(i, j), m01 = id(i, j + 1), m10 = id(i + 1, j), m11 = id(i + 1, j + 1);
      double K[16][16] = {}, F[16] = {};
      for (int qa = 0; qa < 4; ++qa)
        for (int qb = 0; qb < 4; ++qb) {
          const double s = gp[qa], t = gp[qb], w = gw[qa] * gw[qb] * hx_ * hy_;
          const Axis<double> X = axis(s, hx_, 0, 0), Y = axis(t, hy_, 0, 0);
          auto bil = [&](const std::vector<double>& g) {
            return (1 - s) * ((1 - t) * g[m00] + t * g[m01]) + s * ((1 - t) * g[m10] + t * g[m11]);
          };
          auto sx = [&](const std::vector<double>& g) { return ((1 - t) * (g[m10] - g[m00]) + t * (g[m11] - g[m01])) / hx_; };
          auto sy = [&](const std::vector<double>& g) { return ((1 - s) * (g[m01] - g[m00]) + s * (g[m11] - g[m10])) / hy_; };
          const double d[5] = {bil(g1), bil(g2), sx(g1), 0.5 * (sy(g1) + sx(g2)), sy(g2)};
          const double wt[5] = {w, w, w * hh, 2 * w * hh, w * hh};
          double B[5][16];
          for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
              const int k = 4 * a + b;
              B[0][k] = X.d[a] * Y.v[b];
              B[1][k] = X.v[a] * Y.d[b];
              B[2][k] = X.dd[a] * Y.v[b];
              B[3][k] = X.d[a] * Y.d[b];
              B[4][k] = X.v[a] * Y.dd[b];
            }
          for (int q = 0; q < 5; ++q)
            for (int r = 0; r < 16; ++r) {
              F[r] += wt[q] * B[q][r] * d[q];
              for (int c = 0; c < 16; ++c) K[r][c] += wt[q] * B[q][r] * B[q][c];
            }
        }
      for (int r = 0; r < 16; ++r) {
        if (fixed[r]) continue;
        rhs[dof[r]] += F[r];
        for (int c = 0; c < 16; ++c) {
          if (!fixed[c]) trip.emplace_back(dof[r], dof[c], K[r][c]);
          else rhs[dof[r]] -= K[r][c] * value[c];
        }
      }
    }
  for (int m = 0; m < n; ++m)  // held dofs: identity rows
    for (int comp : {1, 2})
      if (held(m, comp)) trip.emplace_back(4 * m + comp, 4 * m + comp, 1.0), rhs[4 * m + comp] = comp == 1 ? g1[m] : g2[m];
  Eigen::SparseMatrix<double> A(ndof, ndof);
  A.setFromTriplets(trip.begin(), trip.end());
  A.coeffRef(0, 0) += A.coeff(0, 0);  // psi(node 0) = 0: the constant is the only null mode
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success)
    throw NumericalError(what + ": the least-squares system of the tension potential is singular");
  const Eigen::VectorXd x = ldlt.solve(rhs);
  node_.resize(static_cast<std::size_t>(n));
  for (int m = 0; m < n; ++m) node_[m] = {x[4 * m], x[4 * m + 1], x[4 * m + 2], x[4 * m + 3]};
  // curvatures past the sides: the mean of the boundary's second derivative (`linear`), or 0
  const double xmax = x0_ + (nx - 1) * hx_, ymax = y0_ + (ny - 1) * hy_;
  auto mean_along = [&](bool along_y, double at, auto second) {
    double sum = 0;
    const int m = along_y ? ny : nx;
    for (int k = 0; k < m; ++k)
      sum += along_y ? second(evaluate(at, y0_ + k * hy_)) : second(evaluate(x0_ + k * hx_, at));
    return sum / m;
  };
  const auto xx = [](const Full& v) { return v.xx; };
  const auto yy = [](const Full& v) { return v.yy; };
  if (t11.below() == Outside::linear) kx_below_ = mean_along(true, x0_, xx), ky_below_ = mean_along(false, y0_, yy);
  if (t11.above() == Outside::linear) kx_above_ = mean_along(true, xmax, xx), ky_above_ = mean_along(false, ymax, yy);
  // stable at rest: a potential whose stiffness there is indefinite gives energy back as soon as
  // one yarn family shortens while the other stretches, and every run starts there
  if (rest >= 0) {
    const Hessian H = hessian(0.0, 0.0);
    const double mean = 0.5 * (H.xx + H.yy), dev = std::hypot(0.5 * (H.xx - H.yy), H.xy);
    rest_stiffness_min_ = mean - dev;
    rest_stiffness_max_ = mean + dev;
  }
  // how far the potential's tensions are from the tables, at the nodes and between them
  double sum = 0;
  int count = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      misfit_.largest_tension_N = std::max({misfit_.largest_tension_N, std::abs(t11.at(i, j)), std::abs(t22.at(i, j))});
      for (const auto& [fx, fy] : {std::pair{0.0, 0.0}, std::pair{0.5, 0.0}, std::pair{0.0, 0.5}, std::pair{0.5, 0.5}}) {
        if ((fx > 0 && i + 1 >= nx) || (fy > 0 && j + 1 >= ny)) continue;
        const double e1 = x0_ + (i + fx) * hx_, e2 = y0_ + (j + fy) * hy_;
        const TensionPair<double> t = tensions(e1, e2);
        for (const double d : {t.t11 - t11(e1, e2), t.t22 - t22(e1, e2)}) {
          sum += d * d;
          ++count;
          if (std::abs(d) > misfit_.max_N) misfit_.max_N = std::abs(d), misfit_.max_at_e1 = e1, misfit_.max_at_e2 = e2;
        }
      }
    }
  misfit_.rms_N = count ? std::sqrt(sum / count) : 0.0;
  if (rest_stiffness_min_ < -1e-6 * std::abs(rest_stiffness_max_)) {
    std::ostringstream o;
    o.precision(3);
    o << what << ": the tension tables are not stable at rest: the potential nearest to them "
      << "(its tensions differ from the tables by " << misfit_.rms_N << " N rms, " << misfit_.max_N
      << " N at most) has stiffness eigenvalues " << rest_stiffness_min_ << " and " << rest_stiffness_max_
      << " N/mm there; one is negative: the fabric would give energy back as one yarn family "
      << "shortens while the other stretches. Tables far from a potential (from few biaxial rays) "
      << "do this. Expected the tables of a stable fabric: from more rays (virtual_tests.k_values, "
      << "e.g. 0, 0.5, 1, 2, inf), or material.tension_interpolation = \"bilinear\" to take them as given";
    throw InputError(o.str());
  }
  // tangent bounds at quarter cells over the grid and one cell beyond it
  for (int a = -4; a <= 4 * (nx - 1) + 4; ++a)
    for (int b = -4; b <= 4 * (ny - 1) + 4; ++b) {
      const double e1 = x0_ + 0.25 * a * hx_, e2 = y0_ + 0.25 * b * hy_;
      const Full v = evaluate(e1, e2);
      max_row_1_ = std::max(max_row_1_, p1_ * std::exp(-e1) * (std::abs(v.xx - v.gx) + std::abs(v.xy)));
      max_row_2_ = std::max(max_row_2_, p2_ * std::exp(-e2) * (std::abs(v.yy - v.gy) + std::abs(v.xy)));
    }
}

TensionPotential::Full TensionPotential::evaluate(double e1, double e2) const {
  int ci, cj;
  double s, t;
  locate(e1, x0_, hx_, nx_, ci, s);
  locate(e2, y0_, hy_, ny_, cj, t);
  const Axis<double> X = axis(s, hx_, kx_below_, kx_above_), Y = axis(t, hy_, ky_below_, ky_above_);
  double c[4][4];
  corner_data(ci, cj, c);
  Full r{0.5 * (X.k * X.past * X.past + Y.k * Y.past * Y.past), X.k * X.past, Y.k * Y.past, X.k, 0, Y.k};
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      r.f += c[a][b] * X.v[a] * Y.v[b];
      r.gx += c[a][b] * X.d[a] * Y.v[b];
      r.gy += c[a][b] * X.v[a] * Y.d[b];
      r.xx += c[a][b] * X.dd[a] * Y.v[b];
      r.xy += c[a][b] * X.d[a] * Y.d[b];
      r.yy += c[a][b] * X.v[a] * Y.dd[b];
    }
  return r;
}

double TensionPotential::energy(double e1, double e2) const { return evaluate(e1, e2).f; }

TensionPair<double> TensionPotential::tensions(double e1, double e2) const {
  return tensions(e1, e2, std::exp(-e1), std::exp(-e2));
}

TensionPotential::Hessian TensionPotential::hessian(double e1, double e2) const {
  const Full v = evaluate(e1, e2);
  return {v.xx, v.xy, v.yy};
}

std::string TensionPotential::misfit_text() const {
  std::ostringstream o;
  o.precision(3);
  o << "tensions as the gradient of one potential (bicubic Hermite, least squares on the tables): "
    << "differ from the tables by " << misfit_.rms_N << " N rms, " << misfit_.max_N
    << " N at most (at eps " << misfit_.max_at_e1 << ", " << misfit_.max_at_e2 << "), of "
    << misfit_.largest_tension_N << " N";
  return o.str();
}

}  // namespace wovenform::common
