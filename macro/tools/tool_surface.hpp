#pragma once
/// Triangulations of the rigid tools' surfaces, for ParaView and pictures (not for contact: the
/// contact uses the exact signed distance of rigid_surface.hpp).
#include <array>
#include <vector>

#include "macro/tools/tool.hpp"

namespace wovenform::macro {

struct SurfaceMesh {
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;  ///< oriented with the outward normal (right hand)
};

/// Axis-aligned box [lo, hi] (mm).
struct Box3 {
  Vec3 lo, hi;
};

/// The surface of `shape` (tool coordinates) where it meets `region`: unbounded shapes (planes,
/// cylinders, the die's face, a punch's walls) are cut at the region's extent. Straight edges
/// of about `size_mm`, arcs in steps of at most 15 deg. Every node lies on the surface (to
/// round-off) and every triangle faces out of the solid. Triangulated shapes come as they are.
SurfaceMesh tool_surface(const Shape& shape, const Box3& region, double size_mm);

}  // namespace wovenform::macro
