#pragma once
/// The blank meshed along the yarns: a lattice of woven quadrilaterals whose edges are the warp
/// and weft directions, clipped by the blank outline; cells the outline cuts become woven
/// triangles that carry the yarn directions as material directions.
#include <array>
#include <string>
#include <vector>

#include "macro/elements/woven_kernel.hpp"

namespace wovenform::macro {

struct FabricMesh {
  std::vector<Vec3> x0;                       ///< reference node positions [mm]
  std::vector<std::array<int, 4>> quads;      ///< xi1 along warp
  std::vector<std::array<int, 3>> tris;
  std::vector<Vec3> tri_warp, tri_weft;       ///< yarn directions per triangle
  Vec3 warp_dir{1, 0, 0}, weft_dir{0, 1, 0};  ///< initial yarn directions of the blank
  double element_size_mm = 0;                 ///< lattice step actually used
  double dropped_area_mm2 = 0;                ///< sliver area left out at the outline
  std::size_t elements() const { return quads.size() + tris.size(); }
};

/// Most lattice cells a blank may have: 100 times the 1.5 mm square box (10 000 elements, the
/// largest run measured), far past what this solver runs in a day.
inline constexpr double max_blank_cells = 4e6;

struct BlankSpec {
  double width_mm = 100;       ///< along x
  double length_mm = 100;      ///< along y
  Vec3 center{0, 0, 0};        ///< blank centre (the blank lies in the plane z = center.z)
  double element_size_mm = 2;  ///< target lattice step along the yarns
  double orientation_deg = 0;  ///< warp direction measured from x (0 -> 0/90, 45 -> +-45)
  bool triangles = false;      ///< split every quadrilateral into two triangles
};

/// Adjusts the step so that 0/90 and +-45 lattices fit the outline exactly (no slivers).
FabricMesh mesh_rectangle(const BlankSpec& spec);

}  // namespace wovenform::macro
