/// `wovenform check FILE [--kind scene|weave|pipeline|tables]`: validates a scene, weave,
/// pipeline or table set as the command that reads it would, without running anything; prints
/// the effective input (every schema default filled in) as JSON on stdout.
#include <iostream>
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/input_check.hpp"

namespace wovenform::pipelines {

void add_check_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string file, kind;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "check",
      "validate a scene (form, drape), weave (mesh, meso, identify), pipeline (run) or table set "
      "without running it;\nprints the effective input, every default filled in, as JSON. Exit 0 "
      "valid, 2 bad input (file, JSON pointer, value, what was expected).");
  cmd->add_option("FILE", opt->file,
                  "scene, weave or pipeline JSON file, or a table set (.h5, CSV table directory "
                  "or its tables.json)")
      ->required();
  cmd->add_option("--kind", opt->kind, "the kind of FILE (default: told by its name and keys)")
      ->check(CLI::IsMember(input_kinds()));
  cmd->callback([opt, &global] {
    const std::string kind = opt->kind.empty() ? detect_input_kind(opt->file) : opt->kind;
    const nlohmann::json input = effective_input(opt->file, kind);
    std::cout << input.dump(2) << "\n";
    if (!global.quiet)
      std::cerr << "check: " << opt->file << ": a valid " << (kind == "tables" ? "table set" : kind)
                << "\n";
  });
}

}  // namespace wovenform::pipelines
