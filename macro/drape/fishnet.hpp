#pragma once
/// Kinematic (fishnet) draping, FORMULATION.md section 3: inextensible yarns, free rotation at the
/// crossovers. From a start node on the surface two generator yarns are walked along discrete
/// geodesics (normal-section steps of chord length h); every other node is the intersection of the
/// surface with the circle of points at chord distance h from its two already placed neighbours
/// (the yarn segments of a cell keep their length, the crossing angle is free). No mechanics, no
/// tool loads: the result is the shear angle field of the Chebyshev net the surface imposes.
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "macro/tools/rigid_surface.hpp"

namespace wovenform::macro {

/// The surface the fabric mid-plane lies on: the points at signed distance `offset_mm` from a
/// shape's surface (outward side), evaluated through `closest` (any Shape, analytic or
/// triangulated).
struct DrapeSurface {
  std::function<SurfacePoint(Vec3)> closest;  ///< signed distance to the shape and outward normal
  double offset_mm = 0;  ///< the fabric lies at distance offset_mm (half thickness)
  /// Level-set value f(x) = distance - offset [mm] and the normal.
  SurfacePoint at(Vec3 x) const {
    SurfacePoint p = closest(x);
    p.distance -= offset_mm;
    return p;
  }
};

struct FishnetSpec {
  Vec3 start{0, 0, 0};  ///< a point on or near the surface (projected onto it)
  Vec3 warp_dir{1, 0,
                0};  ///< start direction of the warp generator (projected on the tangent plane)
  Vec3 weft_dir{0, 1, 0};       ///< start direction of the weft generator
  double cell_mm = 2;           ///< yarn length between crossovers (cell size)
  int i_min = -10, i_max = 10;  ///< warp node index range (node 0 is the start node)
  int j_min = -10, j_max = 10;  ///< weft node index range
  /// Optional: nodes for which this returns false are not placed (nor is anything built on them):
  /// the extent of the mould or of the blank. Arguments: node indices and position.
  std::function<bool(int, int, Vec3)> keep;
  double max_shear_deg = 85;  ///< a cell that closes beyond this angle stops the net there
};

struct Fishnet {
  std::vector<Vec3> x;                      ///< placed nodes [mm]
  std::vector<std::array<int, 2>> node_ij;  ///< lattice indices of each placed node
  std::vector<std::array<int, 4>>
      quads;  ///< cells: (i,j) (i+1,j) (i+1,j+1) (i,j+1); xi1 along warp
  std::vector<std::array<int, 2>> cell_ij;  ///< lattice indices (i, j) of each cell's first node
  std::vector<double> gamma_rad;        ///< shear angle per cell: mean over the 4 sampling points
                                        ///< of pi/2 - angle(g1, g2), as the woven element does
  std::vector<double> yarn_strain_max;  ///< per cell: largest |ln(l/h)| of its 4 yarn segments
  Vec3 start{0, 0, 0}, warp_dir{1, 0, 0},
      weft_dir{0, 1, 0};            ///< start node and tangent start directions
  std::size_t requested_nodes = 0;  ///< nodes in the index range
  std::size_t unplaced_nodes = 0;   ///< outside `keep` or without a solution
  std::size_t failed_nodes = 0;     ///< of those: no intersection / cell beyond max shear
};

/// Projects a point onto the surface (a few closest-point steps). NumericalError if it does not
/// converge (e.g. a triangulated surface farther than its search radius).
Vec3 project_to_surface(const DrapeSurface& s, Vec3 x);

/// Point where the ray x0 + s*dir (s from +reach down to -reach) first meets the surface, coming
/// from +reach (outside). NumericalError if it never does.
Vec3 ray_to_surface(const DrapeSurface& s, Vec3 x0, Vec3 dir, double reach_mm, double step_mm);

/// The fishnet. Throws NumericalError if the start node cannot be placed.
Fishnet drape_fishnet(const DrapeSurface& s, const FishnetSpec& spec);

/// Rotates both start directions by phi about the start normal and keeps the angle with the least
/// area-weighted mean gamma^2 (grid in [-45, 45] deg, then golden section). Returns phi [rad].
double shear_minimising_rotation(const DrapeSurface& s, const FishnetSpec& spec);

}  // namespace wovenform::macro
