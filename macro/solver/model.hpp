#pragma once
/// Everything the explicit solver needs: the fabric (mesh + material), rigid tools, clamps.
#include <string>
#include <vector>

#include "macro/materials/woven_material.hpp"
#include "macro/mesh/blank_mesh.hpp"
#include "macro/tools/tool.hpp"

namespace wovenform::macro {

/// Nodes whose positions are prescribed as a function of one drive displacement d(t):
/// a translation along `axis`, or picture-frame shear about a hinge.
struct Clamp {
  std::string name;
  std::vector<int> nodes;
  enum class Kind {
    translation,    ///< x = X + d axis
    picture_frame,  ///< x = O + F(gamma(d)) (X - O); frame side `frame_side_mm`, hinge O,
                    ///< sides along `side1`, `side2` (unit, orthogonal); d = crosshead displacement
  } kind = Kind::translation;
  Vec3 axis{0, 0, 1};
  Vec3 hinge{0, 0, 0}, side1{1, 0, 0}, side2{0, 1, 0};
  double frame_side_mm = 0;
  double amplitude_mm = 0;  ///< drive displacement at the end of the ramp
  Profile profile = Profile::smooth;
  double ramp_fraction = 1;

  /// Drive displacement at time t of a run of length duration.
  double drive(double t, double duration) const {
    return amplitude_mm * profile_value(profile, t / (ramp_fraction * duration));
  }
  /// Position of a node of reference position X for drive d.
  Vec3 position(Vec3 X, double d) const;
};

/// Picture-frame kinematics (FORMULATION.md): shear angle [rad] for crosshead displacement d.
double picture_frame_gamma(double frame_side_mm, double d);

struct Model {
  FabricMesh mesh;
  WovenMaterial material;
  double thickness_mm = 1;  ///< contact offset is half of it
  std::vector<Tool> tools;
  std::vector<Clamp> clamps;
};

}  // namespace wovenform::macro
