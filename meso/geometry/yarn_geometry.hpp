#pragma once
/// Yarn sections and periodic yarn paths of a unit cell, and the analytic clearance between
/// crossing yarns. Units mm.
///
/// Warp yarn i runs along x at y = (i+1/2) p_warp; weft yarn j runs along y at x = (j+1/2) p_weft.
/// At the crossover of warp i and weft j the upper yarn's centre line is at +(h_lower + gap)/2 and
/// the lower one's at -(h_upper + gap)/2: the two touch with clearance `gap`. Between crossovers
/// of different level the centre line follows a C2 smootherstep 6t^5-15t^4+10t^3 with a flat
/// dwell of half-length d on each crossover; floats (same level) are flat. The section is swept
/// in planes normal to the yarn axis (x = const for warp), stretched by sec(theta) in z so that
/// the section normal to the path keeps its shape and the volume is exactly A * path length.
#include <string>
#include <vector>

#include "meso/geometry/weave_spec.hpp"

namespace wovenform::meso {

/// Half-thickness of the section at normalised width coordinate u in [-1, 1] [mm].
double section_half_thickness(const YarnFamilySpec& f, double u);
/// Exact section area [mm^2].
double section_area(const YarnFamilySpec& f);

/// Centre line z(s) of one yarn, s along the yarn axis, periodic with period n * pitch.
class YarnPath {
 public:
  /// levels[k]: centre height at the crossover s_k = (k+1/2) pitch [mm]; dwell: half-length of
  /// the flat part on each crossover [mm], 0 <= dwell < pitch/2.
  YarnPath(std::vector<double> levels, double pitch, double dwell);
  double z(double s) const;      ///< [mm]
  double slope(double s) const;  ///< dz/ds [-]
  double period() const { return pitch_ * static_cast<double>(levels_.size()); }
  double length() const { return length_; }  ///< arc length over one period [mm]
  double dwell() const { return dwell_; }

 private:
  std::vector<double> levels_;
  double pitch_, dwell_, length_ = 0;
  void locate(double s, int& k, double& t, double& dz_dt_scale) const;
};

struct CellGeometry {
  WeaveSpec spec;
  std::vector<YarnPath> warp_paths;  ///< z(x) of warp i
  std::vector<YarnPath> weft_paths;  ///< z(y) of weft j
  double dwell_fraction = 0;         ///< dwell / pitch chosen for both families
  double min_clearance_mm = 0;       ///< analytic minimum clearance over all crossover footprints
  double max_crimp_angle_deg = 0;    ///< largest path slope angle
  double thickness_mm = 0;           ///< cell thickness (top of highest to bottom of lowest yarn)
};

/// Analytic clearance of the crossover footprints for given paths (negative: interpenetration).
double crossover_clearance(const WeaveSpec& spec, const std::vector<YarnPath>& warp,
                           const std::vector<YarnPath>& weft);

/// Chooses the smallest dwell (smoothest path) for which every crossover footprint keeps at
/// least half of `gap_mm` analytically. InputError (exit 2, with the numbers) when no dwell
/// avoids interpenetration: thickness too large for the crimp the spacing allows.
/// Dwells below min_dwell_fraction * pitch are not tried (the mesher raises it when the faceted
/// mesh measures a negative gap).
CellGeometry build_cell_geometry(const WeaveSpec& spec, const std::string& file,
                                 double min_dwell_fraction = 0);

}  // namespace wovenform::meso
