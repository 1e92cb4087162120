#pragma once
/// The finished load cases of `wovenform meso`, kept in DIR/cases/<case>.json so that a rerun
/// into the same directory (after a kill, a power cut, or an exit 3 in another case) computes
/// only the cases not finished yet. Each file holds the inputs that determine its case, their
/// hash and the result without loss (meso/virtual_tests/load_case_record.hpp); a case is
/// reused only when the inputs it would be computed from now hash the same. A changed input
/// therefore invalidates exactly the cases that read it: a shear setting the shear, a friction
/// every case, grid_points none (the tables are assembled from the cases on every run).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "meso/virtual_tests/virtual_tests.hpp"

namespace wovenform::pipelines {

/// 16 hex digits, FNV-1a 64 of the JSON text of `inputs` (not cryptographic: it tells
/// inputs apart, it does not guard against forgery).
std::string input_hash(const nlohmann::json& inputs);

/// What determines the case `name` ("shear" or biaxial_case_name(k)) of the validated weave
/// document `weave` (defaults filled, overrides applied): the geometry, mesh, material,
/// element and contact parts, the virtual_tests keys that case reads, the ray's k, the mesh
/// preset and the program's version. Not in it: description, source, identification (text),
/// k_values, mirror_balanced (which cases run, not what one gives), grid_points, shear_points
/// (the tables' assembly); for a ray the shear's keys, for the shear the rays' increments and,
/// without a settling step, the rays' ramp (max_strain, explicit_steps_biaxial).
nlohmann::json load_case_inputs(const nlohmann::json& weave, const std::string& density,
                                const std::string& name, double k);

class MesoCaseStore {
 public:
  /// cases_dir: DIR/cases (created by keep() if needed).
  MesoCaseStore(std::string cases_dir, nlohmann::json weave, std::string density);

  /// The case kept with the inputs it would now be computed from, or nothing. `note` (if given)
  /// says why a kept file is not used: its inputs changed (which parts) or it is unreadable.
  std::optional<meso::LoadCaseResult> find(const std::string& name, double k,
                                           std::string* note = nullptr) const;
  /// Writes DIR/cases/<name>.json atomically (write, then rename: a kill leaves the old file
  /// or the new one, never half of one).
  void keep(const meso::LoadCaseResult& r) const;

  std::string path(const std::string& name) const;

 private:
  std::string dir_;
  nlohmann::json weave_;
  std::string density_;
};

}  // namespace wovenform::pipelines
