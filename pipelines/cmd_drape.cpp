#include <iostream>
#include <memory>

#include "common/stopwatch.hpp"
#include "pipelines/compare/report.hpp"
#include "pipelines/commands.hpp"
#include "pipelines/drape_output.hpp"

namespace wovenform::pipelines {

void add_drape_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string scene, out = "out/drape", form;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("drape",
                                     "Kinematic (fishnet) draping of a scene's blank on its mould "
                                     "(the tool named in /drape/tool, default \"punch\",\n"
                                     "at the end of its stroke): inextensible yarns, free rotation "
                                     "at the crossovers, no mechanics.\n"
                                     "Writes DIR/summary.json, elements.csv, result.xdmf + "
                                     "result.h5, shear_angle.png, locking_exceedance.png;\n"
                                     "with --compare-form FORM_DIR also drape_vs_form.json and "
                                     "drape_vs_form.png (maps side by side, difference).");
  cmd->add_option("SCENE", opt->scene, "scene file (JSON)")->required();
  add_output_option(*cmd, opt->out);
  cmd->add_option("--compare-form", opt->form,
                  "output directory of `wovenform form` on the same scene");
  cmd->callback([opt, &global] {
    const auto s = run_drape(opt->scene, opt->out, opt->form, global.quiet);
    if (!global.quiet) {
      std::cout << "drape: " << s["kind"].get<std::string>() << " on "
                << s["tool"].get<std::string>() << ", " << s["elements"] << " cells in "
                << common::format_duration(s["drape_time_s"].get<double>()) << "; max shear angle "
                << compare::fmt(s["max_shear_angle_deg"].get<double>(), 3) << " deg, "
                << compare::fmt(100 * s["locking_exceedance_area_fraction"].get<double>(), 3)
                << " % of the area beyond the locking angle "
                << compare::fmt(s["locking_angle_deg"].get<double>(), 3) << " deg";
      if (s.contains("compare_form"))
        std::cout << "; form - drape: RMS "
                  << compare::fmt(s["compare_form"]["rms_diff_deg"].get<double>(), 3) << " deg, max "
                  << compare::fmt(s["compare_form"]["max_abs_diff_deg"].get<double>(), 3) << " deg";
      std::cout << "; results in " << opt->out << "/\n";
    }
  });
}

}  // namespace wovenform::pipelines
