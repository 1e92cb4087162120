#pragma once
/// The `wovenform` subcommands. Each add_*_command() registers one subcommand on the app;
/// its callback does the work and throws common::InputError / NumericalError on failure,
/// which main() turns into exit codes 2 / 3.
#include <CLI/CLI.hpp>

namespace wovenform::pipelines {

/// Flags common to every subcommand, given before it or after it (the app falls through).
struct GlobalOptions {
  int threads = 0;     ///< 0: OpenMP default
  bool quiet = false;  ///< no progress lines
};

/// The output directory of a subcommand, the same on every one: `-o DIR` / `--output DIR` (the
/// default, dir's value on entry, shown in --help), and `--out DIR`, the older name of meso,
/// mesh, compare and run, kept hidden so that scripts written for it still work.
void add_output_option(CLI::App& cmd, std::string& dir);

void add_form_command(CLI::App& app, const GlobalOptions& global);
void add_mesh_command(CLI::App& app, const GlobalOptions& global);
void add_compare_command(CLI::App& app, const GlobalOptions& global);
void add_meso_command(CLI::App& app, const GlobalOptions& global);
void add_run_command(CLI::App& app, const GlobalOptions& global);
void add_drape_command(CLI::App& app, const GlobalOptions& global);
void add_identify_command(CLI::App& app, const GlobalOptions& global);
void add_check_command(CLI::App& app, const GlobalOptions& global);
/// `wovenform completion bash` (pipelines/cmd_completion.cpp): after every other subcommand.
void add_completion_command(CLI::App& app);

}  // namespace wovenform::pipelines
