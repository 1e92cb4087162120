#pragma once
/// Output of a forming run (ARCHITECTURE.md file contracts): history.csv, elements.csv,
/// result.xdmf + result.h5, shear_angle.png and summary.json, each written atomically.
/// The writer subscribes to the solver; on a numerical failure the caller asks it to keep the
/// last good state and to write a summary with the diagnosis.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/stopwatch.hpp"
#include "common/xdmf_writer.hpp"
#include "macro/scenes/scene.hpp"

namespace wovenform::pipelines {

class FormWriter : public macro::SolverObserver {
 public:
  FormWriter(const macro::Scene& scene, const macro::ExplicitSolver& solver, std::string dir, bool quiet);
  void on_output(const macro::OutputState& s) override;
  /// Writes every file after a complete run; returns the summary.
  nlohmann::json finish(const macro::RunSummary& run);
  /// Keeps what exists after a NumericalError (history so far, the XDMF series up to the last
  /// good step) and writes summary.json with status "failed" and the diagnosis.
  void fail(const std::string& diagnosis);

 private:
  nlohmann::json summary_base() const;
  void write_history();

  const macro::Scene& scene_;
  const macro::ExplicitSolver& solver_;
  std::string dir_;
  bool quiet_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> history_;
  std::unique_ptr<common::XdmfWriter> xdmf_;
  std::vector<std::vector<int>> neighbours_;
  // last output state, kept for the final files
  std::vector<macro::Vec3> x_;
  std::vector<macro::WovenPointState> elem_;
  std::vector<double> wrinkle_;
  double time_s_ = 0;
  common::Clock::time_point started_ = common::Clock::now();  ///< for the progress line
  std::vector<double> tool_d_, tool_f_;
  double max_tool_force_ = 0;
  // picture-frame post-processing: normalized shear force against angle
  std::vector<double> pf_gamma_deg_, pf_fnorm_;
};

/// The solver of a loaded scene (its model checks: a tool inside the blank, degenerate
/// elements), InputError naming the scene file: with macro::load_scene, all `form` does with
/// its input before the first step.
macro::ExplicitSolver form_solver(const macro::Scene& scene);

/// The scene at scene_path with `tables` in place of its material's tables or inline laws (its
/// other material keys stay: areal density, thickness, tension_interpolation) and its tool files
/// made absolute, so that it can be written into another directory (`run`, `form --tables`).
nlohmann::json scene_with_tables(const std::string& scene_path, const std::string& tables);

/// The `form` command's work, for `run` and tests: returns the summary. Throws like the solver.
nlohmann::json run_form(const std::string& scene_path, const std::string& out_dir, int threads, bool quiet);

}  // namespace wovenform::pipelines
