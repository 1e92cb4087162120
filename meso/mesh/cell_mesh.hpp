#pragma once
/// The all-hexahedral periodic unit-cell mesh of a weave, and its checks (cell.json).
/// Each yarn is a structured sweep of an O-grid section (inner block + n_r rings) along its
/// periodic path, one slice plane per step (x = const for warp, y = const for weft), so the two
/// end faces of a yarn match node to node by construction. Units mm.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "meso/geometry/yarn_geometry.hpp"
#include "meso/mesh/hex_mesh.hpp"

namespace wovenform::meso {

/// O-grid quad mesh of one yarn section in (eta across the width, zeta through the thickness).
struct SectionMesh {
  std::vector<Eigen::Vector2d> points;   ///< [mm]
  std::vector<std::array<int, 4>> quads; ///< counter-clockwise in (eta, zeta)
  std::vector<int> boundary;             ///< outer boundary nodes, counter-clockwise
  std::vector<int> boundary_quad;        ///< quad owning boundary edge (boundary[m], boundary[m+1]) as its local edge 1-2
  double area_exact = 0;                 ///< of the shape [mm^2]
  double area_scale = 1;                 ///< uniform scale applied so the polygon area is exact
};

SectionMesh build_section_mesh(const YarnFamilySpec& f, const MeshDensity& m);

/// Sweeps every yarn of the cell. Deterministic: same geometry, same mesh (bit for bit).
HexMesh build_cell_mesh(const CellGeometry& g);

/// Scaled Jacobian of a hexahedron (VTK node order): min over the 8 corners of the determinant of
/// the three normalised edge vectors; 1 for a cube, <= 0 when inverted.
double scaled_jacobian(const HexMesh& mesh, int hex);
/// Volume of a hexahedron by 2x2x2 Gauss [mm^3].
double hex_volume(const HexMesh& mesh, int hex);

/// What cell.json reports (ARCHITECTURE.md "mesh" contract).
struct CellChecks {
  int nodes = 0, hexahedra = 0, other_elements = 0;
  double min_scaled_jacobian = 0;
  std::vector<double> jacobian_bins;    ///< bin edges (-inf, 0, 0.2, 0.3, ..., 1]
  std::vector<int> jacobian_counts;     ///< hexahedra per bin
  double jacobian_p01 = 0, jacobian_p50 = 0;  ///< 1st percentile, median
  double min_gap_mm = 0;                ///< measured on the mesh, node/face-centre to surface
  std::string min_gap_where;
  double analytic_clearance_mm = 0;
  double max_volume_error = 0;          ///< max over yarns |V_mesh / (A L) - 1|
  std::vector<double> yarn_volume_mm3, yarn_expected_mm3;
  double yarn_volume_fraction = 0;      ///< yarn volume / (Lx Ly thickness)
  double fibre_volume_fraction = 0;     ///< of the cell: yarn fraction * fibre fraction in yarns
  bool periodic_complete = false;
  int periodic_pairs = 0;
  double periodic_max_error_mm = 0;
  double thickness_mm = 0, max_crimp_angle_deg = 0, dwell_fraction = 0;
};

CellChecks check_cell_mesh(const HexMesh& mesh, const CellGeometry& g);

/// The checks a cell must pass to be used: min scaled Jacobian > 0.2, min gap >= 0, volume
/// error < 1 %, complete periodic pairs.
bool cell_passes(const CellChecks& c);

/// What spec.section_fit changed: the factor s on the thicknesses (and 1/s on the widths when
/// flattening, up to 0.9 of the spacing), the sections given and used.
struct SectionFitReport {
  SectionFit mode = SectionFit::none;
  double scale = 1;  ///< 1: the sections as given
  YarnFamilySpec warp_given, weft_given, warp_used, weft_used;
  /// Section area used over given (the same section shape: width x thickness).
  double area_ratio_warp() const {
    return warp_used.width_mm * warp_used.thickness_mm / (warp_given.width_mm * warp_given.thickness_mm);
  }
  double area_ratio_weft() const {
    return weft_used.width_mm * weft_used.thickness_mm / (weft_given.width_mm * weft_given.thickness_mm);
  }
  /// Also the factors on the yarns' axial modulus (YarnInfo::fibre_area_ratio).
  nlohmann::json to_json() const;
};

/// Geometry, mesh and checks of a weave. Starts from the analytic dwell and lengthens the dwell
/// (0.025 of the spacing at a time) while the faceted mesh measures a negative gap. With
/// spec.section_fit none the result may still fail the checks (the caller reports it, with
/// feasibility_hint); otherwise, when the sections as given fail, they are scaled by the
/// largest factor that passes (feasible_section_scale). InputError on impossible geometry, with
/// the nearest feasible values.
struct CellResult {
  CellGeometry geometry;
  HexMesh mesh;
  CellChecks checks;
  SectionFitReport fit;
};
CellResult mesh_cell(const WeaveSpec& spec, const std::string& file);

/// The spec's sections scaled by s as `mode` does it (thickness x s; flatten: width / s too,
/// at most 0.9 of the spacing or the width given if wider: a wider yarn crosses its neighbours
/// over a longer length and needs more crimp).
WeaveSpec scaled_sections(WeaveSpec spec, SectionFit mode, double s);
/// The largest s in [0.05, 1] (to 0.2 % of s) at which scaled_sections meshes and passes the
/// checks, scanning down by 0.05 and then bisecting; 0 if none does.
double feasible_section_scale(const WeaveSpec& spec, SectionFit mode, const std::string& file);
/// For a cell that cannot be woven as given: the nearest feasible thicknesses with each mode and
/// how to ask for them ("" if neither mode finds one).
std::string feasibility_hint(const WeaveSpec& spec, const std::string& file);

nlohmann::json cell_json(const HexMesh& mesh, const CellGeometry& g, const CellChecks& c);

}  // namespace wovenform::meso
