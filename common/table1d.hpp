#pragma once
/// Tables on uniform grids: O(1) look-up, linear interpolation, a stated policy outside the grid.
#include <cmath>
#include <string>
#include <vector>

#include "common/lanes.hpp"

namespace wovenform::common {

/// What a table returns outside its grid.
enum class Outside {
  clamp,   ///< the end value
  linear,  ///< linear extrapolation with the slope of the end interval
};

/// y(x) on a uniform grid x_i = x0 + i*dx, i = 0..n-1 (n >= 2).
class Table1D {
 public:
  Table1D() = default;
  /// Throws InputError (naming `what`) if dx <= 0, fewer than 2 values or a value is not finite.
  Table1D(double x0, double dx, std::vector<double> y, Outside below = Outside::clamp,
          Outside above = Outside::linear, std::string what = "table");
  /// Resamples scattered (x sorted strictly increasing) data onto n uniform points by linear
  /// interpolation between the given points (exact at the ends).
  static Table1D resample(const std::vector<double>& x, const std::vector<double>& y, int n,
                          Outside below, Outside above, const std::string& what);

  double operator()(double x) const {
    const double s = (x - x0_) * inv_dx_;
    const int last = static_cast<int>(y_.size()) - 1;
    if (s <= 0.0) {
      return below_ == Outside::clamp ? y_[0] : y_[0] + s * (y_[1] - y_[0]);
    }
    if (s >= last) {
      return above_ == Outside::clamp ? y_[last] : y_[last] + (s - last) * (y_[last] - y_[last - 1]);
    }
    const int i = static_cast<int>(s);
    const double t = s - i;
    return y_[i] + t * (y_[i + 1] - y_[i]);
  }
  /// Four look-ups at once (the same arithmetic per lane; a NaN gets cell 0 and propagates).
  Lanes operator()(Lanes x) const {
    const Lanes s = (x - x0_) * inv_dx_, zero{};
    const double last = static_cast<double>(y_.size()) - 1;
    Lanes c = s > 0.0 ? s : zero;
    c = c < last - 1 ? c : zero + (last - 1);
    const LaneMask i = __builtin_convertvector(c, LaneMask);
    Lanes t = s - __builtin_convertvector(i, Lanes);
    if (below_ == Outside::clamp) t = s <= 0.0 ? zero : t;
    if (above_ == Outside::clamp) t = s >= last ? zero + 1.0 : t;
    Lanes y0, y1;
    for (int l = 0; l < lane_count; ++l) {
      y0[l] = y_[static_cast<std::size_t>(i[l])];
      y1[l] = y_[static_cast<std::size_t>(i[l]) + 1];
    }
    return y0 + t * (y1 - y0);
  }
  /// dy/dx of the interpolant (right derivative at grid points).
  double slope(double x) const {
    const int last = static_cast<int>(y_.size()) - 1;
    double s = (x - x0_) * inv_dx_;
    if (s < 0.0 && below_ == Outside::clamp) return 0.0;
    if (s >= last && above_ == Outside::clamp) return 0.0;
    int i = s < 0.0 ? 0 : (s >= last ? last - 1 : static_cast<int>(s));
    return (y_[i + 1] - y_[i]) * inv_dx_;
  }
  /// Largest |slope| over the grid and its extrapolations (for stable time steps).
  double max_abs_slope() const;

  double x0() const { return x0_; }
  double dx() const { return dx_; }
  double x_last() const { return x0_ + dx_ * (static_cast<double>(y_.size()) - 1); }
  std::size_t size() const { return y_.size(); }
  const std::vector<double>& values() const { return y_; }
  std::vector<double> grid() const;
  Outside below() const { return below_; }
  Outside above() const { return above_; }

 private:
  double x0_ = 0.0, dx_ = 1.0, inv_dx_ = 1.0;
  std::vector<double> y_{0.0, 0.0};
  Outside below_ = Outside::clamp, above_ = Outside::linear;
};

/// Checks used where physics needs them; each throws InputError naming `what`, the index and value.
void check_finite(const std::vector<double>& v, const std::string& what);
void check_non_decreasing(const std::vector<double>& v, const std::string& what);
void check_strictly_increasing(const std::vector<double>& v, const std::string& what);
void check_non_negative(const std::vector<double>& v, const std::string& what);

std::string to_string_g(double v);

}  // namespace wovenform::common
