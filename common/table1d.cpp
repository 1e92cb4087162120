#include "common/table1d.hpp"

#include <algorithm>
#include <cstdio>

#include "common/errors.hpp"

namespace wovenform::common {

std::string to_string_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

Table1D::Table1D(double x0, double dx, std::vector<double> y, Outside below, Outside above,
                 std::string what)
    : x0_(x0), dx_(dx), y_(std::move(y)), below_(below), above_(above) {
  if (!(dx_ > 0.0) || !std::isfinite(dx_) || !std::isfinite(x0_)) {
    throw InputError(what + ": grid start " + to_string_g(x0_) + " and spacing " +
                     to_string_g(dx_) + ", expected a finite start and a spacing > 0");
  }
  if (y_.size() < 2) {
    throw InputError(what + ": " + std::to_string(y_.size()) +
                     " values, expected at least 2 on the grid");
  }
  check_finite(y_, what);
  inv_dx_ = 1.0 / dx_;
}

Table1D Table1D::resample(const std::vector<double>& x, const std::vector<double>& y, int n,
                          Outside below, Outside above, const std::string& what) {
  if (x.size() != y.size()) {
    throw InputError(what + ": " + std::to_string(x.size()) + " abscissae and " +
                     std::to_string(y.size()) + " values, expected the same count");
  }
  if (x.size() < 2) throw InputError(what + ": fewer than 2 points, expected at least 2");
  if (n < 2) throw InputError(what + ": resampling to " + std::to_string(n) + " points, expected >= 2");
  check_finite(x, what + " abscissae");
  check_finite(y, what);
  check_strictly_increasing(x, what + " abscissae");
  const double x0 = x.front(), dx = (x.back() - x.front()) / (n - 1);
  std::vector<double> out(static_cast<std::size_t>(n));
  std::size_t j = 0;
  for (int i = 0; i < n; ++i) {
    const double xi = (i == n - 1) ? x.back() : x0 + i * dx;
    while (j + 2 < x.size() && x[j + 1] < xi) ++j;
    const double t = (xi - x[j]) / (x[j + 1] - x[j]);
    out[static_cast<std::size_t>(i)] = y[j] + t * (y[j + 1] - y[j]);
  }
  return Table1D(x0, dx, std::move(out), below, above, what);
}

double Table1D::max_abs_slope() const {
  double m = 0.0;
  for (std::size_t i = 0; i + 1 < y_.size(); ++i) m = std::max(m, std::abs(y_[i + 1] - y_[i]));
  return m * inv_dx_;
}

std::vector<double> Table1D::grid() const {
  std::vector<double> g(y_.size());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = x0_ + dx_ * static_cast<double>(i);
  return g;
}

void check_finite(const std::vector<double>& v, const std::string& what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError(what + ": value [" + std::to_string(i) + "] is " + to_string_g(v[i]) +
                       ", expected a finite number");
}
void check_non_decreasing(const std::vector<double>& v, const std::string& what) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] < v[i - 1])
      throw InputError(what + ": value [" + std::to_string(i) + "] = " + to_string_g(v[i]) +
                       " is below value [" + std::to_string(i - 1) + "] = " + to_string_g(v[i - 1]) +
                       ", expected non-decreasing values");
}
void check_strictly_increasing(const std::vector<double>& v, const std::string& what) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw InputError(what + ": value [" + std::to_string(i) + "] = " + to_string_g(v[i]) +
                       " does not exceed value [" + std::to_string(i - 1) + "] = " +
                       to_string_g(v[i - 1]) + ", expected strictly increasing values");
}
void check_non_negative(const std::vector<double>& v, const std::string& what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] < 0.0)
      throw InputError(what + ": value [" + std::to_string(i) + "] is " + to_string_g(v[i]) +
                       ", expected >= 0");
}

}  // namespace wovenform::common
