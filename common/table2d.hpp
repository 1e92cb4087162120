#pragma once
/// z(x, y) on a uniform grid, bilinear interpolation, the same outside policy on both axes.
#include <string>
#include <vector>

#include "common/lanes.hpp"
#include "common/table1d.hpp"

namespace wovenform::common {

class Table2D {
 public:
  Table2D() = default;
  /// z is row-major: z[i*ny + j] = z(x0 + i*dx, y0 + j*dy). Throws InputError naming `what`.
  Table2D(double x0, double dx, int nx, double y0, double dy, int ny, std::vector<double> z,
          Outside below, Outside above, std::string what = "table");

  double operator()(double x, double y) const {
    const Loc a = loc(x, x0_, inv_dx_, nx_), b = loc(y, y0_, inv_dy_, ny_);
    const double* z = z_.data() + a.i * ny_ + b.i;
    const double z00 = z[0], z01 = z[1], z10 = z[ny_], z11 = z[ny_ + 1];
    return (1 - a.t) * ((1 - b.t) * z00 + b.t * z01) + a.t * ((1 - b.t) * z10 + b.t * z11);
  }
  /// Four look-ups at once (the same arithmetic per lane).
  Lanes operator()(Lanes x, Lanes y) const {
    const LaneLoc a = loc(x, x0_, inv_dx_, nx_), b = loc(y, y0_, inv_dy_, ny_);
    Lanes z00, z01, z10, z11;
    for (int l = 0; l < lane_count; ++l) {
      const double* z = z_.data() + a.i[l] * ny_ + b.i[l];
      z00[l] = z[0];
      z01[l] = z[1];
      z10[l] = z[ny_];
      z11[l] = z[ny_ + 1];
    }
    return (1 - a.t) * ((1 - b.t) * z00 + b.t * z01) + a.t * ((1 - b.t) * z10 + b.t * z11);
  }
  /// Partial derivative dz/dx (cell-wise constant in x, bilinear in y).
  double slope_x(double x, double y) const;
  double slope_y(double x, double y) const;
  /// max over cells of |dz/dx| (for stable time steps).
  double max_abs_slope_x() const;
  double max_abs_slope_y() const;

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double x0() const { return x0_; }
  double dx() const { return dx_; }
  double y0() const { return y0_; }
  double dy() const { return dy_; }
  std::vector<double> grid_x() const;
  std::vector<double> grid_y() const;
  const std::vector<double>& values() const { return z_; }
  double at(int i, int j) const { return z_[static_cast<std::size_t>(i * ny_ + j)]; }
  Outside below() const { return below_; }
  Outside above() const { return above_; }

 private:
  /// Cell index and local coordinate (outside [0,1] only when extrapolating linearly).
  struct Loc {
    int i;
    double t;
  };
  Loc loc(double v, double v0, double inv_d, int n) const {
    const double s = (v - v0) * inv_d;
    if (s <= 0.0) return {0, below_ == Outside::clamp ? 0.0 : s};
    if (s >= n - 1) return {n - 2, above_ == Outside::clamp ? 1.0 : s - (n - 2)};
    const int i = static_cast<int>(s);
    return {i, s - i};
  }

  /// loc() lane by lane. The cell index is that of loc() for every finite value (a NaN gets
  /// cell 0 and propagates through t); no branches.
  struct LaneLoc {
    LaneMask i;
    Lanes t;
  };
  LaneLoc loc(Lanes v, double v0, double inv_d, int n) const {
    const Lanes s = (v - v0) * inv_d, zero{}, last = zero + (n - 2);
    Lanes c = s > 0.0 ? s : zero;  // NaN -> 0
    c = c < last ? c : last;
    const LaneMask i = __builtin_convertvector(c, LaneMask);
    Lanes t = s - __builtin_convertvector(i, Lanes);
    if (below_ == Outside::clamp) t = s <= 0.0 ? zero : t;
    if (above_ == Outside::clamp) t = s >= n - 1.0 ? zero + 1.0 : t;
    return {i, t};
  }

  double x0_ = 0, dx_ = 1, inv_dx_ = 1, y0_ = 0, dy_ = 1, inv_dy_ = 1;
  int nx_ = 2, ny_ = 2;
  std::vector<double> z_{0, 0, 0, 0};
  Outside below_ = Outside::clamp, above_ = Outside::linear;
};

}  // namespace wovenform::common
