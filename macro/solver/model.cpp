#include "macro/solver/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wovenform::macro {

double picture_frame_gamma(double L, double d) {
  const double c = std::clamp((std::numbers::sqrt2 * L + d) / (2 * L), -1.0, 1.0);
  const double phi = 2 * std::acos(c);  // frame angle
  return 0.5 * std::numbers::pi - phi;
}

Vec3 Clamp::position(Vec3 X, double d) const {
  if (kind == Kind::translation) return X + d * axis;
  const double g = picture_frame_gamma(frame_side_mm, d);
  const Vec3 r = X - hinge;
  const double a = dot(r, side1), b = dot(r, side2);
  const Vec3 rest = r - a * side1 - b * side2;  // out-of-plane part, kept
  const double c = std::cos(0.5 * g), s = std::sin(0.5 * g);
  // side1 -> (cos g/2, sin g/2), side2 -> (sin g/2, cos g/2) in the (side1, side2) basis
  return hinge + rest + (a * c + b * s) * side1 + (a * s + b * c) * side2;
}

}  // namespace wovenform::macro
