#pragma once
/// Material tables on disk (ARCHITECTURE.md "File contracts"): HDF5 (tables.h5) and a CSV export.
///
/// HDF5 layout:
///   /tension/strain_warp (nx), /tension/strain_weft (ny)       log strain [-], uniform grids
///   /tension/T11_N, /tension/T22_N (nx x ny, row-major, i = warp index)   tension per yarn [N]
///   /shear/gamma_rad (n), /shear/C_Nmm (n)                     shear angle [rad], couple per cell
///   [N mm] attributes: root warp_spacing_mm, weft_spacing_mm (double), units (string),
///               provenance_<key> (string, one per provenance entry);
///               /tension and /shear: below, above = "clamp" | "linear" (Outside policy;
///               absent means the Table defaults, clamp below and linear above).
/// CSV export in a directory: tension.csv (eps_warp,eps_weft,T11_N,T22_N; warp index outer),
/// shear.csv (gamma_rad,shear_angle_deg,C_Nmm), and tables.json for what CSV cannot hold
/// (spacings, outside policies, provenance).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/material_tables.hpp"

namespace wovenform::common {

/// Atomic: writes path+".partial", then renames.
void write_tables_h5(const std::string& path, const MaterialTables& t);
/// InputError naming the file and the dataset on anything wrong; runs check_material_tables.
MaterialTables read_tables_h5(const std::string& path);
/// dir/tension.csv, dir/shear.csv, dir/tables.json (each atomic); dir must exist.
void write_tables_csv(const std::string& dir, const MaterialTables& t);
/// What tables.json holds (write_tables_csv): spacings, units, outside policies, provenance.
nlohmann::json tables_json(const MaterialTables& t);
/// Inverse of write_tables_csv; the grids must be uniform (InputError saying so if not).
MaterialTables read_tables_csv(const std::string& dir);

/// Start and spacing of a uniform, increasing grid (relative tolerance 1e-9 of its span);
/// InputError(file, where, ...) if it has fewer than 2 points, is not increasing or not uniform.
struct UniformGrid {
  double x0, dx;
  int n;
};
UniformGrid uniform_grid(const std::vector<double>& x, const std::string& file,
                         const std::string& where);

}  // namespace wovenform::common
