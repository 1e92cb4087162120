#pragma once
/// A structured box of hexahedra as a HexMesh, for solver tests and benchmarks: one yarn, fibres
/// along a given direction, complete in-plane periodic pairs (x and y), cell size = box size.
#include <Eigen/Core>

#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

struct BlockSpec {
  Eigen::Vector3d size{1, 1, 1};                  ///< Lx, Ly, Lz [mm]
  int nx = 1, ny = 1, nz = 1;                     ///< elements per direction
  Eigen::Vector3d fibre{1, 0, 0};                 ///< e1^0 of every element
  Eigen::Vector3d transverse{0, 1, 0};            ///< e2^0 of every element
  Eigen::Vector3d origin{0, 0, 0};                ///< corner at (i, j, k) = 0 [mm]
};

/// Node (i, j, k) has index i + (nx+1) (j + (ny+1) k). Throws InputError on a bad spec.
HexMesh make_structured_block(const BlockSpec& spec);

/// Index of node (i, j, k) of a block made from spec.
inline int block_node(const BlockSpec& s, int i, int j, int k) {
  return i + (s.nx + 1) * (j + (s.ny + 1) * k);
}

}  // namespace wovenform::meso
