#pragma once
/// The one thing meso and macro share: the woven cell's behaviour as tables (paper section 2).
/// Per yarn and per cell, as the paper keeps them; the cell size is stored with them.
#include <map>
#include <string>

#include "common/table1d.hpp"
#include "common/table2d.hpp"

namespace wovenform::common {

struct MaterialTables {
  Table2D t11_N;          ///< warp tension per yarn [N] over (eps_warp, eps_weft), log strain
  Table2D t22_N;          ///< weft tension per yarn [N] over (eps_warp, eps_weft)
  Table1D c_Nmm;          ///< shear couple per cell [N mm] over gamma [rad]
  double warp_spacing_mm = 0;  ///< p1: distance between neighbouring warp yarns
  double weft_spacing_mm = 0;  ///< p2: distance between neighbouring weft yarns
  std::map<std::string, std::string> provenance;  ///< source, input, version, time, notes
};

/// Checks physics of a table set: finite, tensions >= 0, tension non-decreasing in its own
/// strain, C non-decreasing for gamma >= 0, spacings > 0. Throws InputError naming `what`.
void check_material_tables(const MaterialTables& t, const std::string& what);

}  // namespace wovenform::common
