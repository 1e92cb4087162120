#pragma once
// The distorted periodic block and yarn law shared by the periodic-condition tests and the
// explicit-versus-Newton tests.
#include <Eigen/Core>

#include "meso/mesh/structured_block.hpp"
#include "meso/materials/yarn_fibre_frame.hpp"

namespace wovenform::meso::test {

inline YarnParams block_yarn() {
  YarnParams p;
  p.E1 = 2.0e4;
  p.E_eps = 20.0;
  p.E0_crush = 1.0e4;
  p.nu12 = 0.2;
  p.nu13 = 0.2;
  p.G12 = p.G13 = p.G23 = 5.0;
  return p;
}

/// 3x3x2 periodic block with perturbed interior nodes (periodicity is kept).
inline HexMesh distorted_periodic_block(BlockSpec& spec) {
  spec.size = {2.0, 1.5, 0.4};
  spec.nx = spec.ny = 3;
  spec.nz = 2;
  spec.fibre = Eigen::Vector3d(1, 0.2, 0.1);
  HexMesh mesh = make_structured_block(spec);
  for (int k = 0; k <= 2; ++k)
    for (int j = 1; j < 3; ++j)
      for (int i = 1; i < 3; ++i)
        mesh.nodes[block_node(spec, i, j, k)] +=
            Eigen::Vector3d(0.12 * ((i + j) % 2 - 0.5), 0.08 * ((i + 2 * j) % 3 - 1), 0.0);
  return mesh;
}

}  // namespace wovenform::meso::test
