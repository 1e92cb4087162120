#pragma once
/// The `meso` command's work (ARCHITECTURE.md "meso" contract), for `run` and tests: mesh the
/// weave, run the virtual tests (biaxial rays and shear, load cases in parallel), write
///   DIR/tables.h5 (+ DIR/tables_csv/: tension.csv, shear.csv, tables.json),
///   DIR/cases/<case>.csv (every converged increment), DIR/summary.json,
/// each atomically. Returns the summary. A load case that fails keeps the others: the files are
/// written with status "failed_cases" and the diagnosis, then NumericalError is thrown (exit 3).
#include <nlohmann/json.hpp>
#include <string>

namespace wovenform::pipelines {

struct MesoRunOptions {
  std::string density = "default";  ///< mesh preset: coarse, default, fine
  int threads = 2;                   ///< load cases at a time
  bool quiet = false;
  /// Overrides of the weave's "virtual_tests" keys (tests use them for short runs).
  nlohmann::json overrides = nlohmann::json::object();
};

nlohmann::json run_meso(const std::string& weave_path, const std::string& out_dir,
                        const MesoRunOptions& options);

/// Hash (16 hex digits, FNV-1a 64) of what determines the tables: the validated weave document
/// with defaults, the mesh preset, the overrides and the program version.
std::string meso_input_hash(const std::string& weave_path, const MesoRunOptions& options);

}  // namespace wovenform::pipelines
