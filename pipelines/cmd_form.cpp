#include <filesystem>
#include <iostream>
#include <memory>

#include "common/atomic_file.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "pipelines/compare/report.hpp"
#include "pipelines/commands.hpp"
#include "pipelines/form_output.hpp"

namespace wovenform::pipelines {

void add_form_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string scene, out = "out/form", tables;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "form",
      "Macro forming of a scene: woven-cell explicit solver between rigid tools.\n"
      "Kinds: square_box, hemisphere, picture_frame, bias_extension, general (data/schemas/scene.schema.json).\n"
      "Writes DIR/summary.json, history.csv, elements.csv, result.xdmf + result.h5 (ParaView), shear_angle.png.");
  cmd->add_option("SCENE", opt->scene, "scene file (JSON)")->required();
  add_output_option(*cmd, opt->out);
  cmd->add_option("--tables", opt->tables,
                  "material tables (tables.h5 of `wovenform meso`, or a CSV table directory) in "
                  "place of the scene's; the scene run is written to DIR/scene.json");
  cmd->callback([opt, &global] {
    std::string scene = opt->scene;
    if (!opt->tables.empty()) {
      if (!std::filesystem::exists(opt->tables))
        throw common::InputError("--tables", "", opt->tables, "an existing tables.h5 or table directory");
      std::filesystem::create_directories(opt->out);
      scene = opt->out + "/scene.json";
      common::write_text_atomic(scene, scene_with_tables(opt->scene, opt->tables).dump(2) + "\n");
    }
    const auto s = run_form(scene, opt->out, global.threads, global.quiet);
    if (!global.quiet)
      std::cout << "form: " << s["kind"].get<std::string>() << ", " << s["elements"] << " elements, " << s["steps"]
                << " steps in " << common::format_duration(s["wall_time_s"].get<double>())
                << "; max shear angle " << compare::fmt(s["max_shear_angle_deg"].get<double>(), 3)
                << " deg, energy balance error "
                << compare::fmt(100 * s["energy_balance_rel_error"].get<double>(), 2)
                << " %; results in " << opt->out << "/\n";
  });
}

}  // namespace wovenform::pipelines
