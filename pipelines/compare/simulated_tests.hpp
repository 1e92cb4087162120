#pragma once
/// Simulated tests beside the measurements (issue 6): the macro picture frame and bias extension
/// run with the tables being compared, their curves against the Cao et al. 2008 data, the
/// departure of the simulated central shear from the ideal bias-extension kinematics, and an
/// optional speed-against-error study (mesh size and time-step factor against wall time).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/material_tables.hpp"
#include "pipelines/compare/report.hpp"

namespace wovenform::pipelines::compare {

/// Ideal bias-extension central shear angle [rad] at crosshead displacement d [mm] for a W x H
/// specimen (Cao 2008 Eq. 13): gamma = pi/2 - 2 acos((D + d) / (sqrt(2) D)), D = H - W.
double bias_extension_ideal_gamma(double d_mm, double width_mm, double length_mm);

/// Normalized shear force F_sh [N/mm] of a bias-extension force curve (Cao 2008 Eq. 18, from
/// Eq. 16 with C_s = F_sh cos gamma), solved from small angles upward on a uniform gamma grid of
/// `step_deg` with gamma from Eq. 13; F_sh(gamma/2) is interpolated on the part already solved
/// (the first point, whose half angle lies below the first grid point, is solved implicitly with
/// F_sh linear from 0). Input: displacement [mm] increasing, force [N]. Output: gamma [deg] and
/// F_sh [N/mm], up to the largest angle the curve reaches.
struct NormalizedCurve {
  std::vector<double> gamma_deg, fnorm_N_per_mm;
};
NormalizedCurve bias_extension_normalize(const std::vector<double>& d_mm, const std::vector<double>& force_N,
                                         double width_mm, double length_mm, double step_deg = 0.25);

/// One forming run of the study: a scene written into `dir`/scene.json from the shipped scene of
/// `kind` (data/scenes/<kind>.json) with material.tables = tables_path (absolute), the mesh size,
/// the duration (<= 0: the shipped one) and the time-step factor (<= 0: the default), no XDMF and
/// no picture; then `run_form` with one thread. Returns the summary.
struct SimRun {
  std::string kind, dir;
  double element_mm = 0, duration_s = 0, time_step_factor = 0;
  nlohmann::json summary;
};
SimRun run_simulated(const std::string& kind, const std::string& tables_path, const std::string& dir,
                     double element_mm, double duration_s, double time_step_factor = 0, bool quiet = true);

/// Picture-frame run -> F_norm(gamma) from summary.json's "picture_frame" block.
NormalizedCurve picture_frame_curve(const SimRun& r);

/// Bias-extension run -> (top clamp displacement [mm], force [N]) from history.csv.
void bias_extension_force(const SimRun& r, std::vector<double>& d_mm, std::vector<double>& force_N);

/// Mean shear angle [deg] over the elements of zone C (ideal three-zone partition of the
/// reference specimen, element centroids at least `margin_mm` inside the zone) from the run's
/// elements.csv (final state) and the scene's reference mesh. Also returns the element count.
double bias_extension_zone_c_mean_deg(const SimRun& r, double margin_mm, int* n_elements = nullptr);

/// Largest relative difference [-] of a picture-frame curve from the exact answer
/// F_norm = C(gamma) / (p1 p2 cos gamma) of the tables over [lo_deg, hi_deg].
double picture_frame_max_rel_error(const NormalizedCurve& c, const common::MaterialTables& t, double lo_deg,
                                   double hi_deg);

struct ExtraOutputs {
  std::vector<ReportSection> sections;
  nlohmann::json json = nlohmann::json::object();
};

/// Picture frame (14 mm, 1 s) and bias extension (7 mm, 0.3 s) with the tables, against
/// cao2008/pf_plain_normalized, cao2008/be_plain_normalized and
/// cao2008/be_plain_force_displacement, plus the zone-C departure. Runs in out_dir/sim_*.
ExtraOutputs simulated_tests(const std::string& tables_path, const common::MaterialTables& t,
                             const std::string& out_dir, bool quiet);

/// Speed against error: picture frame (28, 20, 14 mm; 20 mm also at time-step factor 0.5) against
/// the exact answer over 5-55 deg, bias extension (10, 7, 5 mm) zone C against the finest run,
/// square box (6, 5, 4 mm) max and mean |gamma| against the finest run; one thread, one run after
/// another, in out_dir/speed/*. A table and a log-log SVG plot (error against wall time).
ExtraOutputs speed_study(const std::string& tables_path, const common::MaterialTables& t,
                         const std::string& out_dir, bool quiet);

}  // namespace wovenform::pipelines::compare
