/// `wovenform run PIPELINE.json [-o DIR]`: weave -> tables (cached) -> forming -> comparison.
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/run_pipeline.hpp"

namespace wovenform::pipelines {

void add_run_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string pipeline, out = "out/run";
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("run", "weave -> tables -> forming -> comparison in one command");
  cmd->add_option("pipeline", opt->pipeline, "pipeline description (data/pipelines/*.json)")
      ->required();
  add_output_option(*cmd, opt->out);
  cmd->callback([opt, &global] { run_pipeline(opt->pipeline, opt->out, global.threads, global.quiet); });
}

}  // namespace wovenform::pipelines
