#pragma once
/// A rigid tool: a surface, a motion along one axis, and its contact parameters.
#include <string>
#include <variant>

#include "macro/tools/rigid_surface.hpp"

namespace wovenform::macro {

using Shape = std::variant<PlaneShape, SphereShape, CylinderShape, HemispherePunchShape,
                           RoundedBoxPunchShape, DieOpeningShape, TriangulatedShape>;

/// Time profile of a prescribed quantity: value(t) = amplitude * p(t / duration).
enum class Profile {
  linear,  ///< p(s) = s
  smooth,  ///< p(s) = s^3 (10 - 15 s + 6 s^2): zero velocity and acceleration at both ends
};
double profile_value(Profile p, double s);

struct ToolMotion {
  enum class Kind { fixed, displacement, force } kind = Kind::fixed;
  Vec3 axis{0, 0, -1};        ///< unit direction of motion (and of the reported force)
  double amplitude = 0;       ///< displacement [mm] or force [N] along axis
  Profile profile = Profile::smooth;
  double ramp_fraction = 1;   ///< the profile runs over this fraction of the duration, then holds
  double mass_t = 0;          ///< force-driven tools: rigid-body mass [t] (0: chosen by the solver)
};

struct Tool {
  std::string name;
  Shape shape;
  ToolMotion motion;
  double friction = 0.2;  ///< Coulomb coefficient against the fabric
};

/// Signed distance and outward normal of the tool translated by `offset`.
inline SurfacePoint tool_closest(const Tool& t, Vec3 offset, Vec3 x) {
  return std::visit([&](const auto& s) { return closest(s, x - offset); }, t.shape);
}

}  // namespace wovenform::macro
