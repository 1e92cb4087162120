#pragma once
/// `wovenform identify`: the inverse method. Named yarn or contact parameters of a weave
/// (keys of its "material" or "contact" object) are fitted to a measured normalized shear
/// force curve (picture frame or bias extension) at chosen shear angles: least squares on
/// ln(C_model / C_target) by Levenberg-Marquardt (default) or NLopt's LN_BOBYQA, within bounds.
/// Target at each angle: the geometric mean over the laboratories of F_norm converted to a
/// couple per crossover cell, C = F_norm cos(gamma) p_warp p_weft (FORMULATION.md section 1).
/// Error reported: the RMS over the angles of ln(C_model / C_target).
/// The model is a std::function, so tests can pass an analytic curve instead of the meso shear.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "pipelines/compare/dataset.hpp"

namespace wovenform::pipelines {

/// One fitted parameter of the weave document.
struct FitParameter {
  std::string name;             ///< key, e.g. "G_MPa"
  std::string pointer;          ///< JSON pointer in the weave document, e.g. "/material/G_MPa"
  double initial = 0;           ///< value in the weave document (schema default if absent)
  double lower = 0, upper = 0;  ///< bounds, units of the parameter
  bool log_scale = false;       ///< optimized in ln(x) (when lower > 0), linearly otherwise
};

/// One fit point: a shear angle and the measured couple there.
struct FitTarget {
  double gamma_deg = 0;    ///< shear angle [deg]
  double f_norm_N_mm = 0;  ///< geometric mean over the laboratories of F_norm [N/mm]
  double couple_Nmm = 0;   ///< target C per crossover cell [N mm]
  /// Per laboratory (Curve::group): geometric mean of its curves' F_norm [N/mm] and how many.
  std::vector<std::string> labs;
  std::vector<double> lab_f_norm_N_mm;
  std::vector<int> lab_curves;
  int curves_skipped_non_positive = 0;  ///< curves covering the angle with F_norm <= 0 (not used)
};

/// The targets at points_deg from a normalized shear force dataset, with the yarn spacings
/// [mm]. InputError naming the dataset and the point when no curve covers a point (or none
/// gives a positive value there) or when the dataset is not a normalized shear force.
std::vector<FitTarget> fit_targets(const compare::Dataset& data,
                                   const std::vector<double>& points_deg, double warp_spacing_mm,
                                   double weft_spacing_mm);

/// A model shear curve: records of the couple per crossover cell against the shear angle.
struct ModelCurve {
  bool ok = true;
  std::string diagnosis;           ///< why it failed (empty when ok)
  std::vector<double> gamma_rad;   ///< increasing [rad]
  std::vector<double> couple_Nmm;  ///< C per crossover cell [N mm]
  /// Per record, when the model has them (the meso shear): quasi-static or not, kinetic over
  /// stored energy, damping over the work put in since the last record, hourglass over internal.
  std::vector<bool> quasi_static;
  std::vector<double> kinetic_share, damping_share, hourglass_share;
};
/// Parameter values (units of the parameters, order of the FitParameters) -> model curve.
using ShearModel = std::function<ModelCurve(const std::vector<double>& values)>;

/// One call of the model.
struct Evaluation {
  int index = 0;                   ///< 1-based
  std::vector<double> values;      ///< parameter values
  double error = 0;                ///< RMS of ln(C_model / C_target), or the penalty
  std::vector<double> couple_Nmm;  ///< model C at each fit point [N mm] (NaN when failed)
  double wall_s = 0;
  bool ok = true;
  std::string diagnosis;
  /// A model that stopped past the last fit point: its curve up to there is used, and why it
  /// stopped is kept here (a ramp to well beyond the points, as on a fine cell).
  std::string stopped_past_points;
};

/// levenberg_marquardt: least squares on the residuals ln(C_model / C_target), with a Jacobian
/// by forward differences (n evaluations per accepted step), steps large enough to see through
/// the model's scatter; bobyqa: NLopt's LN_BOBYQA on their mean square (a quadratic model of
/// the objective alone, about twice the evaluations on smooth curves, and stalls where the
/// model scatters).
enum class FitMethod { levenberg_marquardt, bobyqa };
FitMethod fit_method_from_string(const std::string& name);  ///< "lm", "bobyqa"
std::string to_string(FitMethod method);

struct FitOptions {
  FitMethod method = FitMethod::levenberg_marquardt;
  int max_evals = 40;
  double xtol_rel = 1e-3;     ///< relative change of every parameter that stops the fit
  /// Forward-difference step of the Jacobian, relative to the parameter (levenberg_marquardt):
  /// 10 % sees through a scatter of a few 0.1 % in C (it is a secant, not a tangent).
  double fd_step_rel = 0.1;
  double ftol_rms = 1e-8;     ///< error (RMS of the log ratios) that stops the fit
  double failure_error = 10;  ///< error given to an evaluation whose model failed
  /// Several parameter vectors at once (the MPI ranks of `identify`): their curves, each with
  /// its wall time [s], the same as the model's one by one. Levenberg-Marquardt gives it the
  /// points of each Jacobian; unset: one by one.
  std::function<std::vector<std::pair<ModelCurve, double>>(
      const std::vector<std::vector<double>>&)>
      batch_model;
  /// Called after every evaluation (progress lines, evaluations.csv).
  std::function<void(const Evaluation&)> on_evaluation;
};

struct FitResult {
  std::vector<double> values;      ///< the best parameter values found
  double error = 0;                ///< their error
  std::vector<double> couple_Nmm;  ///< their model C at the fit points [N mm]
  int best = 0;                    ///< index (1-based) of the best evaluation
  ModelCurve best_curve;           ///< its model curve
  std::vector<Evaluation> evaluations;
  std::string stop_reason;  ///< e.g. "XTOL_REACHED" (NLopt's names, and FTOL_REACHED)
  FitMethod method = FitMethod::levenberg_marquardt;
  /// levenberg_marquardt: the last Jacobian, d ln(C_model / C_target) / d ln x at each point
  /// [point][parameter] (a linear parameter: per relative change of its initial value), taken
  /// about evaluation `jacobian_at`; empty with bobyqa.
  std::vector<std::vector<double>> elasticity;
  int jacobian_at = 0;
  /// From it: a scatter of s in every ln C (independent) gives s * scatter_per_scatter[i] in
  /// ln x_i (sqrt of the diagonal of (J^T J)^-1), with the correlation of the parameters'
  /// errors (close to +-1: the curve does not tell them apart); empty when J^T J is singular.
  std::vector<double> scatter_per_scatter;
  std::vector<std::vector<double>> correlation;
  double wall_s = 0;
};

/// RMS over the points of ln(C_model / C_target); C_model from the curve, linear between its
/// records. A model couple <= 0 counts as 1e-3 of the target (ln = -6.9). Sets `couple_Nmm`.
/// Returns false (and the diagnosis) when the curve does not reach a point.
bool fit_error(const ModelCurve& curve, const std::vector<FitTarget>& targets, double& error,
               std::vector<double>& couple_Nmm, std::string& diagnosis);

/// Minimizes the error over the parameters' bounds from their initial values, with
/// options.method.
/// A failed model gives the penalty error and the fit goes on; NumericalError (with the model's
/// diagnosis) when the first evaluation fails. Exceptions of the model are rethrown.
FitResult fit_parameters(const std::vector<FitParameter>& params,
                         const std::vector<FitTarget>& targets, const ShearModel& model,
                         const FitOptions& options);

/// The parameters named on the command line ("G_MPa", "friction", or "material/G_MPa") in a
/// schema-validated weave document: keys of the schema's material then contact properties, of
/// type number. bounds: "LO:HI" per name (or empty: [x0 / 10, 10 x0] clipped to the schema's
/// limits). InputError naming `file` and the option on an unknown name, inverted bounds, bounds
/// outside the schema's limits or an initial value outside its bounds.
std::vector<FitParameter> resolve_fit_parameters(const nlohmann::json& weave,
                                                 const nlohmann::json& schema,
                                                 const std::vector<std::string>& names,
                                                 const std::vector<std::string>& bounds,
                                                 const std::string& file);

struct IdentifyOptions {
  std::string data;                        ///< dataset name or CSV file
  std::vector<std::string> fit;            ///< parameter names
  std::vector<double> points_deg{30, 50};  ///< fit points [deg]
  std::vector<std::string> bounds;         ///< "LO:HI" per parameter (empty: defaults)
  std::string density = "default";         ///< mesh preset
  int max_evals = 40;
  std::string optimizer = "lm";  ///< "lm" (Levenberg-Marquardt) or "bobyqa"
  int shear_steps = 0;  ///< explicit shear ramp steps (0: the weave's, scaled to the angle)
  /// The explicit drive of the evaluations: "fixed" (its rate held, explicit_adaptive_rate off:
  /// C a smooth function of the parameters, as an optimizer needs; a record that is not
  /// quasi-static fails the evaluation in stop mode) or "adaptive" (the weave's own setting).
  std::string drive = "fixed";
  int threads = 2;      ///< threads of one shear case (work sharing)
  bool quiet = false;
};

/// The whole command: validate, mesh once, fit, write DIR/identified_weave.json,
/// DIR/evaluations.csv, DIR/summary.json (atomically). Returns the summary. InputError (exit 2)
/// on bad input before any solve; NumericalError (exit 3) when the first evaluation fails,
/// after writing summary.json with status "failed".
nlohmann::json run_identify(const std::string& weave_path, const std::string& out_dir,
                            const IdentifyOptions& options);

}  // namespace wovenform::pipelines
