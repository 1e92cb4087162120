#pragma once
/// Rigid tool surfaces as signed distance functions: distance(x) > 0 outside the tool's solid,
/// with the outward unit normal. Analytic shapes (exact distance near the surface) and
/// triangulated surfaces (STL, gmsh .msh) share the same interface.
#include <memory>
#include <array>
#include <string>
#include <vector>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

struct SurfacePoint {
  double distance;  ///< signed distance to the surface [mm], > 0 outside the solid
  Vec3 normal;      ///< outward unit normal at the closest point
};

/// Shapes, in tool coordinates (the tool's translation is applied by the caller).
struct PlaneShape {  ///< solid behind the plane: {x : (x - point) . normal <= 0}
  Vec3 point, normal;
};
struct SphereShape {  ///< ball
  Vec3 center;
  double radius;
};
struct CylinderShape {  ///< infinite circular cylinder
  Vec3 point, axis;
  double radius;
};
struct HemispherePunchShape {  ///< half ball of radius R at `center` continued by a cylinder along +axis
  Vec3 center, axis;
  double radius;
};
/// Rounded rectangle footprint in the xy plane: half sizes a (x), b (y), corner radius rc.
struct RoundedRect {
  double a, b, rc;
};
/// Box punch pointing along -axis: bottom face at `bottom` (its centre), footprint `rect`,
/// profile radius rp between the bottom face and the walls; the walls extend along +axis.
struct RoundedBoxPunchShape {
  Vec3 bottom;
  RoundedRect rect;
  double rp;
  int up_sign = 1;  ///< +1: walls above the bottom face (punch acting downwards)
};
/// Flat tool face at `top` (height along up), solid below it except for an opening of footprint
/// `rect`; the opening edge is rounded with the fillet radius rf. up_sign = -1 flips it (blank holder).
struct DieOpeningShape {
  Vec3 top;
  RoundedRect rect;
  double rf;
  int up_sign = 1;
};
/// Triangulated surface; the outward side is given by the triangle orientation (right hand).
struct TriangulatedShape {
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
  struct Bvh;
  std::shared_ptr<const Bvh> bvh;  ///< built by make_triangulated
  double search_radius_mm = 5;      ///< points farther than this from every triangle report +inf
};

SurfacePoint closest(const PlaneShape& s, Vec3 x);
SurfacePoint closest(const SphereShape& s, Vec3 x);
SurfacePoint closest(const CylinderShape& s, Vec3 x);
SurfacePoint closest(const HemispherePunchShape& s, Vec3 x);
SurfacePoint closest(const RoundedBoxPunchShape& s, Vec3 x);
SurfacePoint closest(const DieOpeningShape& s, Vec3 x);
SurfacePoint closest(const TriangulatedShape& s, Vec3 x);

/// Builds the bounding-volume tree; throws InputError on an empty or degenerate surface.
TriangulatedShape make_triangulated(std::vector<Vec3> nodes, std::vector<std::array<int, 3>> tris,
                                    double search_radius_mm, const std::string& what);
/// Readers: ASCII or binary STL; gmsh .msh 4.1 ASCII (its triangles). Throw InputError naming the file and line.
TriangulatedShape read_stl(const std::string& path, double search_radius_mm);
TriangulatedShape read_msh_triangles(const std::string& path, double search_radius_mm);

/// Signed distance of a point to a rounded rectangle in the plane (< 0 inside) and its gradient.
double rounded_rect_distance(const RoundedRect& r, double x, double y, double& gx, double& gy);

}  // namespace wovenform::macro
