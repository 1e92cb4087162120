#pragma once
/// A PNG picture of the unit cell: yarn surfaces seen obliquely from above, z-buffered and
/// Lambert-shaded, warp blue, weft orange.
#include <string>

#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

/// Writes an RGB PNG of width x height pixels, atomically.
void write_cell_png(const HexMesh& mesh, const std::string& path, int width = 960, int height = 640);

}  // namespace wovenform::meso
