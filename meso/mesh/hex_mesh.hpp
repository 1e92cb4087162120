#pragma once
/// The unit-cell mesh as the meso solver sees it: the contract between meso/mesh (which builds it
/// with gmsh) and meso/solver, contact, constraints and virtual_tests (which use it).
/// Units mm. Node order of a hexahedron: gmsh/VTK (bottom face 0-1-2-3 counter-clockwise seen
/// from +zeta, top face 4-5-6-7 above it).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace wovenform::meso {

enum class YarnFamily { warp, weft };

struct YarnInfo {
  std::string name;   ///< physical group name, e.g. "warp_0"
  YarnFamily family;  ///< warp yarns run along x, weft yarns along y
  /// Area of the section given over the section meshed (section_fit: 1 when the sections mesh
  /// as given). The meshed section holds the fibres of the given one, so the yarn law's axial
  /// modulus is taken times this ratio: each yarn keeps its axial stiffness E1 A.
  double fibre_area_ratio = 1;
};

/// A quadrilateral face on a yarn surface (outward normal by right-hand rule of the node order).
struct SurfaceQuad {
  std::array<int, 4> nodes;
  int hex;  ///< the hexahedron it bounds
};

/// A node on the +x (or +y) boundary and its image on the -x (or -y) boundary:
/// X[image] = X[node] - shift_x * Lx - shift_y * Ly (shift in {0,1} per direction).
struct PeriodicPair {
  int node;
  int image;
  int shift_x;
  int shift_y;
};

struct HexMesh {
  std::vector<Eigen::Vector3d> nodes;            ///< reference coordinates [mm]
  std::vector<std::array<int, 8>> hexes;         ///< connectivity, 0-based node indices
  std::vector<int> hex_yarn;                     ///< yarn index per hexahedron
  std::vector<Eigen::Vector3d> hex_fibre_dir;    ///< unit fibre direction e1^0 per hexahedron
  std::vector<Eigen::Vector3d> hex_transverse;   ///< unit e2^0 (in the section, across the width)
  std::vector<YarnInfo> yarns;
  std::vector<std::vector<SurfaceQuad>> yarn_surface;  ///< outer surface of each yarn
  std::vector<PeriodicPair> periodic;            ///< complete set for in-plane periodicity
  double cell_x_mm = 0;                          ///< period Lx (warp direction)
  double cell_y_mm = 0;                          ///< period Ly (weft direction)
  double warp_spacing_mm = 0;                    ///< p1: distance between warp yarns
  double weft_spacing_mm = 0;                    ///< p2: distance between weft yarns
};

}  // namespace wovenform::meso
