#pragma once
/// Whether the unit cell is its own mirror image with warp and weft exchanged: a swap of the
/// in-plane axes (x, y) -> (y, x), with any of x -> -x, y -> -y, z -> -z and a translation,
/// that maps every node onto a node (modulo the periods) and every hexahedron's centroid onto
/// the centroid of a hexahedron of the other family. Then the biaxial ray eps22 = k eps11 is the
/// ray k' = 1 / k with T11 and T22 exchanged (a balanced fabric: T11(a, b) = T22(b, a)), and
/// the virtual tests need only compute one of the two.
#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

/// tol_mm: how far an image may lie from the node or centroid it lands on [mm].
bool warp_weft_mirror(const HexMesh& mesh, double tol_mm = 1e-6);

}  // namespace wovenform::meso
