#include "meso/virtual_tests/ray_potential.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/errors.hpp"

namespace wovenform::meso {

namespace {
/// The basis along one direction: its second derivative is the hat of half-width h centred at
/// c; S its first derivative (a smooth step from 0 to h), Phi its value.
struct Basis {
  double hat, step, value;
};
Basis basis(double x, double c, double h) {
  const double u = (x - c) / h;
  if (u <= -1) return {0, 0, 0};
  if (u <= 0) return {1 + u, 0.5 * h * (1 + u) * (1 + u), h * h * (1 + u) * (1 + u) * (1 + u) / 6};
  if (u <= 1) return {1 - u, h * (1 - 0.5 * (1 - u) * (1 - u)), h * h * (u + (1 - u) * (1 - u) * (1 - u) / 6)};
  return {0, h, h * h * u};
}
}  // namespace

std::vector<double> nonnegative_least_squares(const std::vector<double>& a, int m, int n,
                                              const std::vector<double>& b) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Mat> A(a.data(), m, n);
  const Eigen::Map<const Eigen::VectorXd> B(b.data(), m);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(n, false);
  // the least-squares solution on the passive columns, 0 elsewhere
  auto solve_passive = [&] {
    std::vector<int> cols;
    for (int j = 0; j < n; ++j)
      if (passive[j]) cols.push_back(j);
    Eigen::MatrixXd Ap(m, static_cast<int>(cols.size()));
    for (int k = 0; k < static_cast<int>(cols.size()); ++k) Ap.col(k) = A.col(cols[k]);
    const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(B);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < static_cast<int>(cols.size()); ++k) z[cols[k]] = zp[k];
    return z;
  };
  const double tol = 1e-12 * std::max(1.0, (A.transpose() * B).cwiseAbs().maxCoeff());
  for (int outer = 0; outer < 3 * n; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (B - A * x);
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!passive[j] && w[j] > tol && (best < 0 || w[j] > w[best])) best = j;
    if (best < 0) return {x.data(), x.data() + n};
    passive[best] = true;
    for (int inner = 0; inner <= n; ++inner) {
      const Eigen::VectorXd z = solve_passive();
      double alpha = 1;
      bool feasible = true;
      for (int j = 0; j < n; ++j)
        if (passive[j] && z[j] <= 0) {
          feasible = false;
          alpha = std::min(alpha, x[j] / (x[j] - z[j]));
        }
      if (feasible) {
        x = z;
        break;
      }
      x += alpha * (z - x);
      for (int j = 0; j < n; ++j)
        if (passive[j] && x[j] <= 1e-14 * std::max(1.0, x.cwiseAbs().maxCoeff())) passive[j] = false, x[j] = 0;
    }
  }
  throw common::NumericalError("non-negative least squares: no convergence in " + std::to_string(3 * n) +
                               " active-set steps");
}

RayPotential::RayPotential(const std::vector<RayPoint>& points, double emax, double p1, double p2,
                           int directions, int knots, double floor_share)
    : p1_(p1), p2_(p2) {
  if (!(emax > 0) || !(p1 > 0) || !(p2 > 0) || directions < 2 || knots < 1)
    throw common::InputError("ray potential: expected emax, spacings > 0, >= 2 directions, >= 1 knot");
  for (int d = 0; d < directions; ++d) {
    const double a = 0.5 * M_PI * d / (directions - 1);
    const double cs = d == directions - 1 ? 0.0 : std::cos(a), sn = d == 0 ? 0.0 : std::sin(a);
    const double h = emax * (cs + sn) / knots;
    for (int k = 1; k <= knots; ++k) {
      nx_.push_back(cs);
      ny_.push_back(sn);
      c_.push_back(h * k);
      h_.push_back(h);
    }
  }
  const int n = static_cast<int>(c_.size());
  std::vector<const RayPoint*> data;
  for (const RayPoint& p : points)
    if (p.e1 != 0 || p.e2 != 0) data.push_back(&p);
  if (data.empty()) throw common::InputError("ray potential: no strained state on the rays");
  // rows: dpsi/de1 and dpsi/de2 at each point (weighted), then the ridge
  const int md = 2 * static_cast<int>(data.size()), m = md + n;
  std::vector<double> a(static_cast<std::size_t>(m) * n, 0.0), b(m, 0.0);
  for (const RayPoint* p : data) largest_ = std::max({largest_, std::abs(p->t11), std::abs(p->t22)});
  const double floor = floor_share * largest_;
  for (int i = 0; i < static_cast<int>(data.size()); ++i) {
    const RayPoint& p = *data[i];
    const double w1 = 1.0 / std::hypot(p.t11, floor), w2 = 1.0 / std::hypot(p.t22, floor);
    b[2 * i] = w1 * p.t11 * std::exp(p.e1) / p1;
    b[2 * i + 1] = w2 * p.t22 * std::exp(p.e2) / p2;
    for (int k = 0; k < n; ++k) {
      const double r = basis(nx_[k] * p.e1 + ny_[k] * p.e2, c_[k], h_[k]).step;
      a[static_cast<std::size_t>(2 * i) * n + k] = w1 * nx_[k] * r;
      a[static_cast<std::size_t>(2 * i + 1) * n + k] = w2 * ny_[k] * r;
    }
  }
  // ridge: 1e-4 of the columns' rms norm, so that a hat few points reach stays small (scaled to
  // unit norm, such a hat took weights of 1e28 on two rays)
  double norm2 = 0;
  for (int i = 0; i < md * n; ++i) norm2 += a[i] * a[i];
  const double ridge = 1e-4 * std::sqrt(norm2 / n);
  for (int k = 0; k < n; ++k) a[static_cast<std::size_t>(md + k) * n + k] = ridge;
  std::vector<double> x = nonnegative_least_squares(a, m, n, b);
  w_.resize(n);
  for (int k = 0; k < n; ++k) w_[k] = x[k], used_ += w_[k] > 0;
  double sum = 0;
  for (const RayPoint* p : data) {
    double t11, t22;
    tensions(p->e1, p->e2, t11, t22);
    for (const double d : {t11 - p->t11, t22 - p->t22}) {
      sum += d * d;
      if (std::abs(d) > max_) max_ = std::abs(d), max_e1_ = p->e1, max_e2_ = p->e2;
    }
  }
  rms_ = std::sqrt(sum / (2.0 * data.size()));
}

void RayPotential::tensions(double e1, double e2, double& t11, double& t22) const {
  double g1 = 0, g2 = 0;
  for (std::size_t k = 0; k < w_.size(); ++k) {
    const double r = w_[k] * basis(nx_[k] * e1 + ny_[k] * e2, c_[k], h_[k]).step;
    g1 += nx_[k] * r;
    g2 += ny_[k] * r;
  }
  t11 = p1_ * std::exp(-e1) * g1;
  t22 = p2_ * std::exp(-e2) * g2;
}

double RayPotential::energy(double e1, double e2) const {
  double f = 0;
  for (std::size_t k = 0; k < w_.size(); ++k) {
    f += w_[k] * basis(nx_[k] * e1 + ny_[k] * e2, c_[k], h_[k]).value;
  }
  return f;
}

void RayPotential::hessian(double e1, double e2, double& xx, double& xy, double& yy) const {
  xx = xy = yy = 0;
  for (std::size_t k = 0; k < w_.size(); ++k) {
    const double s = w_[k] * basis(nx_[k] * e1 + ny_[k] * e2, c_[k], h_[k]).hat;
    xx += s * nx_[k] * nx_[k];
    xy += s * nx_[k] * ny_[k];
    yy += s * ny_[k] * ny_[k];
  }
}

std::string RayPotential::text() const {
  std::ostringstream o;
  o.precision(3);
  o << "the rays' tensions as the gradient of one convex energy (" << used_ << " of " << terms()
    << " stiffness hats along strain combinations, non-negative least squares): it differs from the rays by "
    << rms_ << " N rms, " << max_ << " N at most (at eps " << max_e1_ << ", " << max_e2_ << "), of "
    << largest_ << " N";
  return o.str();
}

}  // namespace wovenform::meso
