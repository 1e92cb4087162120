/// `wovenform meso WEAVE.json [-o DIR] [--density coarse|default|fine]`: virtual tests on the
/// unit cell -> DIR/tables.h5, DIR/tables_csv/, DIR/cases/*.csv, DIR/summary.json.
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/meso_output.hpp"

namespace wovenform::pipelines {

void add_meso_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string weave, out = "out/meso", density = "default";
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "meso", "virtual tests on the unit cell (biaxial k-sweep, in-plane shear) -> tables.h5");
  cmd->add_option("weave", opt->weave, "weave description (data/weaves/*.json)")->required();
  add_output_option(*cmd, opt->out);
  cmd->add_option("--density", opt->density, "mesh density: coarse, default (as in the file), fine")
      ->check(CLI::IsMember({"coarse", "default", "fine"}));
  cmd->callback([opt, &global] {
    MesoRunOptions o;
    o.density = opt->density;
    o.threads = global.threads > 0 ? global.threads : 2;
    o.quiet = global.quiet;
    run_meso(opt->weave, opt->out, o);
  });
}

}  // namespace wovenform::pipelines
