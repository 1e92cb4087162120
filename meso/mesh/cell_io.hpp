#pragma once
/// Files of a unit-cell mesh: gmsh .msh 4.1 (written and read through the gmsh API) and Abaqus
/// .inp. Physical groups: one volume per yarn ("warp_0"), its lateral (contact) surface
/// ("warp_0_surface") and its two periodic end faces ("warp_0_xmin"/"warp_0_xmax", weft: y).
#include <string>

#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

/// gmsh .msh 4.1, written atomically. gmsh errors become common::NumericalError.
void write_cell_msh(const HexMesh& mesh, const std::string& path);

/// Reads a file written by write_cell_msh. Fibre directions are the hexahedron axes (bottom to
/// top face centroid), periodic pairs are matched from the end-face groups. InputError on a file
/// gmsh cannot read or one without the expected groups.
HexMesh read_cell_msh(const std::string& path);

/// Abaqus .inp: nodes, C3D8R per yarn (ELSET=WARP_0 ...), NSET per yarn surface, *SURFACE per
/// yarn (element faces), NSETs PERIODIC_X_PLUS / PERIODIC_X_MINUS (and Y) listed pair by pair.
void write_cell_inp(const HexMesh& mesh, const std::string& path);

}  // namespace wovenform::meso
