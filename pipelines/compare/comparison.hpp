#pragma once
/// Model against measurement on the same quantity: error measures over the common range and the
/// fraction of the range where the model lies inside the spread between laboratories.
#include <functional>
#include <string>
#include <vector>

#include "common/material_tables.hpp"
#include "pipelines/compare/dataset.hpp"

namespace wovenform::pipelines::compare {

/// A model prediction as a polyline, x increasing, in the dataset's units.
struct ModelCurve {
  std::string label;
  std::vector<double> x, y;
};

/// Normalized shear force from the tables (FORMULATION.md section 1):
/// F_norm(gamma) = C(gamma) / (p1 p2 cos gamma) [N/mm] against gamma [deg], sampled every
/// `step_deg` over the table's own gamma grid clipped to [0, max_deg] (no extrapolation).
ModelCurve model_normalized_shear_force(const common::MaterialTables& t, double max_deg = 85.0,
                                        double step_deg = 0.25);

/// Bias-extension force [N] against crosshead displacement [mm] for a W x H specimen from the
/// tables through the ideal three-zone kinematics (Cao 2008 Eqs. 13-15, inextensible yarns, no
/// slip): F = C_s(g) A_C dg/dd + C_s(g/2) A_B dg/dd / 2, C_s = C/(p1 p2), A_C = (2HW - 3W^2)/2,
/// A_B = W^2, dg/dd = sqrt(2)/(L0 sin theta), L0 = H - W, g = 90 deg - 2 theta. Up to the
/// displacement where the table's gamma range or max_deg ends.
ModelCurve model_bias_extension_force(const common::MaterialTables& t, double width_mm,
                                      double length_mm, double max_deg = 85.0, int n = 400);

/// Yarn tension T11 [N per yarn] along eps22 = ratio * eps11 for eps11 over the table's grid
/// (x: log strain [-]). No measurement to compare with (no biaxial data stored).
ModelCurve model_warp_tension(const common::MaterialTables& t, double ratio);

/// Errors of the model against one measured curve on their common x range (model - measured).
struct CurveError {
  std::string label, group;
  bool overlap = false;        ///< false: no common range (the other fields are 0)
  double x_min = 0, x_max = 0;  ///< common range
  int n = 0;                   ///< points of the uniform comparison grid used
  double rms = 0;              ///< sqrt(mean (model - measured)^2) [y unit]
  double max_abs = 0;          ///< max |model - measured| [y unit]
  double x_at_max = 0;         ///< where max_abs occurs [x unit]
  double mean = 0;             ///< mean (model - measured): > 0 model too high [y unit]
  double rms_relative = 0;     ///< rms / rms of the measured values on the range [-]
};

/// Where >= 2 laboratories cover x: the band [min, max] of their curves, and whether the model is in it.
struct Spread {
  bool available = false;
  std::string reason;            ///< why not available
  std::vector<double> x, lo, hi;  ///< grid points where the band exists
  std::vector<int> inside;        ///< 1 if lo <= model <= hi at x
  int n_inside = 0;
  double fraction_inside = 0;  ///< n_inside / x.size()
};

struct Comparison {
  std::string dataset_name, model_label;
  Quantity quantity = Quantity::normalized_shear_force;
  std::string x_column, x_unit, y_quantity, y_unit;
  std::vector<ModelCurve> models;     ///< one, or one per measured curve (per specimen)
  std::vector<int> model_of_curve;    ///< index into models for each dataset curve
  std::vector<CurveError> curves;     ///< one per dataset curve, same order
  int n_overlapping = 0;              ///< curves with a common range
  double rms = 0;                     ///< sqrt(mean over overlapping curves of rms^2)
  double max_abs = 0;                 ///< largest max_abs over the curves
  std::string max_abs_curve;          ///< where it occurs
  Spread spread;
};

/// Grid step of the error measures in x units (0.1 deg or 0.1 mm).
inline constexpr double comparison_step = 0.1;

/// Error measures and spread for a model given per measured curve (`model_for(curve)`), as for
/// force-displacement data where each specimen has its own model curve. `same_model`: the model
/// does not depend on the curve (enables the laboratory spread). InputError if no curve has a
/// common range with its model (the message gives both ranges).
Comparison compare_dataset(const Dataset& d, const std::function<ModelCurve(const Curve&)>& model_for,
                           bool same_model);

/// The tables against a dataset: F_norm(gamma) for shear-force data, the ideal-kinematics
/// bias-extension force for force-displacement data.
Comparison compare_tables(const common::MaterialTables& t, const Dataset& d,
                          const std::string& model_label);

/// Hook for simulated tests (macro picture frame / bias extension): a curve of normalized shear
/// force [N/mm] against shear angle [deg] against a normalized-shear-force dataset. InputError on
/// unequal lengths, fewer than 2 points, non-finite values, gamma not increasing, or a dataset of
/// another quantity.
Comparison compare_curve(const std::vector<double>& gamma_deg,
                         const std::vector<double>& fnorm_N_per_mm, const Dataset& d,
                         const std::string& model_label = "simulation");

/// Error of a model curve against one reference polyline on the common range (uniform grid of
/// `step`, no interpolation across reference gaps > max_gap). Exposed for studies (e.g. runs
/// against the finest run).
CurveError curve_error(const ModelCurve& model, const std::vector<double>& x,
                       const std::vector<double>& y, double max_gap, double step = comparison_step);

}  // namespace wovenform::pipelines::compare
