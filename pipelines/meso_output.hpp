#pragma once
/// The `meso` command's work (ARCHITECTURE.md "meso" contract), for `run` and tests: mesh the
/// weave, run the virtual tests (biaxial rays and shear, load cases in parallel), write
///   DIR/tables.h5 (+ DIR/tables_csv/: tension.csv, shear.csv, tables.json),
///   DIR/cases/<case>.csv (every converged increment), DIR/summary.json,
/// each atomically, summary.json last: it is what marks a finished run (removed first, with the
/// tables, when a run starts). Each case computed is kept in DIR/cases/<case>.json as soon as
/// it ends and reused by a later run into DIR with the same inputs (pipelines/meso_case_store.hpp;
/// "reused" per case in summary.json). DIR is locked for the run (common/directory_lock.hpp: a
/// second run into it exits 2). Returns the summary. A load case that fails keeps the others:
/// the files are written with status "failed_cases" and the diagnosis, then NumericalError is
/// thrown (exit 3).
#include <nlohmann/json.hpp>
#include <string>

#include "meso/geometry/weave_spec.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

namespace wovenform::pipelines {

struct MesoRunOptions {
  std::string density = "default";  ///< mesh preset: coarse, default, fine
  int threads = 2;                   ///< load cases at a time
  bool quiet = false;
  /// Overrides of the weave's "virtual_tests" keys (tests use them for short runs).
  nlohmann::json overrides = nlohmann::json::object();
};

/// The weave document the virtual tests run on: validated against weave.schema.json with the
/// overrides in its virtual_tests (InputError naming the file, and the overrides if any).
nlohmann::json meso_weave_document(const std::string& weave_path, const MesoRunOptions& options);

/// What `meso` reads from the weave before meshing it: the document, the geometry with the
/// mesh preset and the virtual tests' settings, each checked (InputError naming the file).
struct MesoInputs {
  nlohmann::json doc;
  meso::WeaveSpec weave;
  meso::VirtualTestSpec spec;   ///< explicit steps scaled to the meshed density
  double steps_factor = 1;      ///< that scale (meso::scale_explicit_steps)
};
MesoInputs load_meso_inputs(const std::string& weave_path, const MesoRunOptions& options);

nlohmann::json run_meso(const std::string& weave_path, const std::string& out_dir,
                        const MesoRunOptions& options);

/// Hash (16 hex digits, FNV-1a 64) of what determines the tables: the validated weave document
/// with defaults, the mesh preset, the overrides and the program version.
std::string meso_input_hash(const std::string& weave_path, const MesoRunOptions& options);

}  // namespace wovenform::pipelines
