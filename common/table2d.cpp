#include "common/table2d.hpp"

#include <algorithm>
#include <cmath>

#include "common/errors.hpp"

namespace wovenform::common {

Table2D::Table2D(double x0, double dx, int nx, double y0, double dy, int ny, std::vector<double> z,
                 Outside below, Outside above, std::string what)
    : x0_(x0), dx_(dx), y0_(y0), dy_(dy), nx_(nx), ny_(ny), z_(std::move(z)), below_(below),
      above_(above) {
  if (!(dx_ > 0) || !(dy_ > 0) || !std::isfinite(dx_) || !std::isfinite(dy_))
    throw InputError(what + ": grid spacings " + to_string_g(dx_) + ", " + to_string_g(dy_) +
                     ", expected finite spacings > 0");
  if (nx_ < 2 || ny_ < 2)
    throw InputError(what + ": grid " + std::to_string(nx_) + " x " + std::to_string(ny_) +
                     ", expected at least 2 x 2");
  if (z_.size() != static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_))
    throw InputError(what + ": " + std::to_string(z_.size()) + " values, expected " +
                     std::to_string(nx_ * ny_) + " (" + std::to_string(nx_) + " x " +
                     std::to_string(ny_) + ")");
  check_finite(z_, what);
  inv_dx_ = 1.0 / dx_;
  inv_dy_ = 1.0 / dy_;
}

double Table2D::slope_x(double x, double y) const {
  const double s = (x - x0_) * inv_dx_;
  if ((s < 0 && below_ == Outside::clamp) || (s >= nx_ - 1 && above_ == Outside::clamp)) return 0.0;
  const Loc a = loc(x, x0_, inv_dx_, nx_), b = loc(y, y0_, inv_dy_, ny_);
  const double d0 = at(a.i + 1, b.i) - at(a.i, b.i), d1 = at(a.i + 1, b.i + 1) - at(a.i, b.i + 1);
  return ((1 - b.t) * d0 + b.t * d1) * inv_dx_;
}

double Table2D::slope_y(double x, double y) const {
  const double s = (y - y0_) * inv_dy_;
  if ((s < 0 && below_ == Outside::clamp) || (s >= ny_ - 1 && above_ == Outside::clamp)) return 0.0;
  const Loc a = loc(x, x0_, inv_dx_, nx_), b = loc(y, y0_, inv_dy_, ny_);
  const double d0 = at(a.i, b.i + 1) - at(a.i, b.i), d1 = at(a.i + 1, b.i + 1) - at(a.i + 1, b.i);
  return ((1 - a.t) * d0 + a.t * d1) * inv_dy_;
}

double Table2D::max_abs_slope_x() const {
  double m = 0;
  for (int i = 0; i + 1 < nx_; ++i)
    for (int j = 0; j < ny_; ++j) m = std::max(m, std::abs(at(i + 1, j) - at(i, j)));
  return m * inv_dx_;
}
double Table2D::max_abs_slope_y() const {
  double m = 0;
  for (int i = 0; i < nx_; ++i)
    for (int j = 0; j + 1 < ny_; ++j) m = std::max(m, std::abs(at(i, j + 1) - at(i, j)));
  return m * inv_dy_;
}

std::vector<double> Table2D::grid_x() const {
  std::vector<double> g(static_cast<std::size_t>(nx_));
  for (int i = 0; i < nx_; ++i) g[static_cast<std::size_t>(i)] = x0_ + i * dx_;
  return g;
}
std::vector<double> Table2D::grid_y() const {
  std::vector<double> g(static_cast<std::size_t>(ny_));
  for (int j = 0; j < ny_; ++j) g[static_cast<std::size_t>(j)] = y0_ + j * dy_;
  return g;
}

}  // namespace wovenform::common
