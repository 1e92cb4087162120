#pragma once
/// `wovenform drape`: the kinematic (fishnet) baseline on a scene's mould, its output
/// (summary.json, elements.csv, result.xdmf + result.h5, shear_angle.png, locking_exceedance.png)
/// and the comparison with a `form` result (drape_vs_form.json, drape_vs_form.png).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "macro/drape/fishnet.hpp"
#include "macro/scenes/scene.hpp"

namespace wovenform::pipelines {

/// Locking angle [rad] from a shear law: the first angle (past the softest point in 0..40 deg)
/// where the tangent dC/dgamma reaches `factor` times its smallest value there. 0 if never (to 80
/// deg).
double locking_angle_from_shear(const macro::WovenMaterial& m, double factor = 10);

/// The fishnet of a scene (surface, start, directions and region from its "drape" object).
struct SceneDrape {
  macro::Fishnet net;
  std::vector<macro::Vec3> x_ref;  ///< per node: its reference position in the flat blank [mm]
  std::string tool;
  double cell_mm = 0, depth_mm = 0, offset_mm = 0, rotation_rad = 0;
  double drape_time_s = 0;
};
SceneDrape drape_scene(const macro::Scene& scene);

/// Drape vs form on the drape's cells: each cell takes the shear of the form element nearest to it,
/// if within `match_mm` (else NaN). With the form run's blank mesh (`mesh`, the same scene: one
/// elements.csv row per mesh element) "nearest" is by reference position in the flat blank (the
/// same material point); otherwise by final position.
struct DrapeFormComparison {
  std::vector<double> drape_deg, form_deg;  ///< per drape cell
  std::string matched_by;                   ///< "reference position" or "final position"
  double match_mm = 0;
  double mean_gap_mm = 0, max_gap_mm = 0;  ///< distance between matched final centroids
  std::size_t matched = 0;
  double rms_diff_deg = 0, max_abs_diff_deg = 0,
         mean_diff_deg = 0;                            ///< form - drape on matched cells
  double max_abs_drape_deg = 0, max_abs_form_deg = 0;  ///< on matched cells
};
DrapeFormComparison compare_with_form(const SceneDrape& d, const std::string& form_dir,
                                      const macro::FabricMesh* mesh = nullptr);

/// The whole command: returns the summary (also written to out_dir/summary.json).
nlohmann::json run_drape(const std::string& scene_path, const std::string& out_dir,
                         const std::string& compare_form_dir, bool quiet);

}  // namespace wovenform::pipelines
