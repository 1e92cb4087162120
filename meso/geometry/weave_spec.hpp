#pragma once
/// A woven fabric as the user describes it (data/weaves/*.json, data/schemas/weave.schema.json).
/// Units mm. Warp yarns run along x and are stacked in y; weft yarns run along y, stacked in x.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace wovenform::meso {

enum class SectionShape { lenticular, ellipse, power_ellipse };

/// One yarn family (warp or weft).
struct YarnFamilySpec {
  double spacing_mm = 0;    ///< distance between neighbouring yarns of the family [mm]
  double width_mm = 0;      ///< section width [mm]
  double thickness_mm = 0;  ///< section thickness [mm]
  SectionShape shape = SectionShape::lenticular;
  double power = 0.5;       ///< power-ellipse exponent (only for power_ellipse)
};

/// Structured mesh density of one yarn.
struct MeshDensity {
  int elements_width = 8;                ///< hexahedra across the width
  int elements_thickness = 4;            ///< hexahedra through the thickness (even, >= 4)
  int elements_between_crossovers = 8;   ///< hexahedra along the yarn per crossover interval (even)
};

/// What the mesher may change when the given sections cannot be woven at their spacings
/// (crossing yarns collide): none (the cell fails with the nearest feasible values), thickness
/// (both families' thicknesses scaled down until the cell meshes), flatten (thickness scaled
/// down and width up by the same factor, so a section keeps its area, the width held at most
/// at 0.9 of the spacing or at the width given if wider).
enum class SectionFit { none, thickness, flatten };
const char* to_string(SectionFit f);

struct WeaveSpec {
  std::string name;
  /// pattern[i][j] = true: warp i passes over weft j. Size n_warp x n_weft.
  std::vector<std::vector<bool>> pattern;
  YarnFamilySpec warp, weft;
  double fibre_volume_fraction = 0.6;  ///< inside a yarn
  double gap_mm = 0.01;                ///< clearance between crossing yarns at a crossover [mm]
  MeshDensity mesh;
  SectionFit section_fit = SectionFit::none;

  int n_warp() const { return static_cast<int>(pattern.size()); }
  int n_weft() const { return pattern.empty() ? 0 : static_cast<int>(pattern[0].size()); }
  /// Cell period along x = n_weft * weft spacing [mm].
  double cell_x() const { return n_weft() * weft.spacing_mm; }
  /// Cell period along y = n_warp * warp spacing [mm].
  double cell_y() const { return n_warp() * warp.spacing_mm; }
};

/// Builds the spec from a schema-validated document (defaults filled). Throws InputError
/// (naming `file` and the JSON pointer) on a ragged pattern or an impossible geometry.
WeaveSpec weave_from_json(const nlohmann::json& doc, const std::string& file);

/// load_validated against weave.schema.json, then weave_from_json.
WeaveSpec load_weave(const std::string& path);

/// Throws InputError with the numbers when the weave cannot be built: yarns as wide as or wider
/// than their spacing, a yarn that never interlaces, odd or too small element counts.
/// (Interpenetration is checked by the geometry, which knows the yarn paths.)
void check_weave(const WeaveSpec& spec, const std::string& file);

/// "mesh" preset: "coarse" (about 1/3 of the elements of the spec), "default" (the spec as
/// given), "fine" (about 3x). InputError on another name.
WeaveSpec with_density(WeaveSpec spec, const std::string& preset);

const char* to_string(SectionShape s);

}  // namespace wovenform::meso
