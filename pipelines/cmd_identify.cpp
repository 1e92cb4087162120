/// `wovenform identify WEAVE.json --data DATASET --fit NAME[,NAME...] [--points DEG[,DEG...]]
/// [--bounds LO:HI[,LO:HI...]] [--density coarse|default|fine] [--max-evals N]
/// [--drive fixed|adaptive] [-o DIR]`:
/// fits yarn or contact parameters of the weave to a measured shear curve (NLopt LN_BOBYQA on
/// the meso shear test) -> DIR/identified_weave.json, DIR/evaluations.csv, DIR/summary.json.
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/compare/dataset.hpp"
#include "pipelines/identify/identify.hpp"

namespace wovenform::pipelines {

void add_identify_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string weave, out = "out/identify";
    IdentifyOptions run;
  };
  auto opt = std::make_shared<Options>();
  std::string names;
  for (const auto& n : compare::dataset_names()) names += "\n  " + n;
  auto* cmd = app.add_subcommand(
      "identify",
      "fit material/contact parameters of a weave to a measured shear curve (inverse method: "
      "meso shear test + Levenberg-Marquardt) -> identified_weave.json, evaluations.csv, "
      "summary.json");
  cmd->add_option("weave", opt->weave, "weave description (data/weaves/*.json)")->required();
  cmd->add_option("--data", opt->run.data,
                  "normalized shear force dataset (picture frame or bias extension): name or CSV "
                  "file; names:" +
                      names)
      ->required();
  cmd->add_option("--fit", opt->run.fit,
                  "parameters to fit: keys of the weave's material or contact object (e.g. G_MPa, "
                  "E_eps_MPa, friction, or material/G_MPa), comma separated")
      ->required()
      ->delimiter(',');
  cmd->add_option("--points", opt->run.points_deg,
                  "shear angles of the fit [deg], comma separated (default 30,50)")
      ->delimiter(',');
  cmd->add_option("--bounds", opt->run.bounds,
                  "LO:HI per parameter in the order of --fit, comma separated (default "
                  "[x0/10, 10 x0] within the schema's limits)")
      ->delimiter(',');
  cmd->add_option("--density", opt->run.density,
                  "mesh density: coarse, default (as in the file), fine")
      ->check(CLI::IsMember({"coarse", "default", "fine"}));
  cmd->add_option("--max-evals", opt->run.max_evals, "largest number of shear tests (default 40)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--drive", opt->run.drive,
                  "explicit drive of the evaluations: fixed (default: a held rate, so that C is a "
                  "smooth function of the parameters) or adaptive (the weave's setting)")
      ->check(CLI::IsMember({"fixed", "adaptive"}));
  cmd->add_option("--optimizer", opt->run.optimizer,
                  "lm (default: Levenberg-Marquardt on the log ratios, with the parameters' "
                  "sensitivity at the end) or bobyqa (NLopt's LN_BOBYQA)")
      ->check(CLI::IsMember({"lm", "bobyqa"}));
  add_output_option(*cmd, opt->out);
  // Hidden: the explicit shear ramp's steps (tests use it for short runs).
  cmd->add_option("--shear-steps", opt->run.shear_steps,
                  "steps of the explicit shear ramp (default: the weave's, per degree)")
      ->check(CLI::Range(100, 10000000))
      ->group("");
  cmd->callback([opt, &global] {
    IdentifyOptions o = opt->run;
    o.threads = global.threads > 0 ? global.threads : 2;
    o.quiet = global.quiet;
    run_identify(opt->weave, opt->out, o);
  });
}

}  // namespace wovenform::pipelines
