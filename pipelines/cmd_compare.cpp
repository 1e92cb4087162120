/// `wovenform compare TABLES --data DATASET [--data ...] [-o DIR]`: the tables' predictions beside
/// stored measurements (data/experiments); writes DIR/compare.json and DIR/report.html.
/// `--simulate` adds the macro picture frame and bias extension run with the tables beside the
/// measurements; `--speed-study` adds the mesh-size / time-step study (a benchmark of minutes).
#include <iostream>
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/compare/dataset.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "pipelines/compare/report.hpp"
#include "pipelines/compare/simulated_tests.hpp"

namespace wovenform::pipelines {

void add_compare_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string tables, out = "out/compare";
    std::vector<std::string> data;
    bool simulate = false, speed_study = false;
  };
  auto opt = std::make_shared<Options>();
  std::string names;
  for (const auto& n : compare::dataset_names()) names += "\n  " + n;
  auto* cmd = app.add_subcommand("compare", "model tables against stored experiments (report.html, compare.json)");
  cmd->add_option("tables", opt->tables, "material tables: a .h5 file or a CSV table directory")->required();
  cmd->add_option("--data", opt->data,
                  "dataset name or CSV file (repeatable; required unless --simulate or --speed-study); names:" + names);
  cmd->add_flag("--simulate", opt->simulate,
                "also run the macro picture frame (14 mm) and bias extension (7 mm, 115 x 230) with the tables "
                "and compare them with cao2008 (about a minute on one core)");
  cmd->add_flag("--speed-study", opt->speed_study,
                "also run the speed-against-error study (picture frame, bias extension, square box; 3 mesh "
                "sizes each, one thread; a few minutes)");
  add_output_option(*cmd, opt->out);
  cmd->callback([opt, &global] {
    if (opt->data.empty() && !opt->simulate && !opt->speed_study)
      throw common::InputError("compare: give --data DATASET, --simulate or --speed-study");
    const auto tables = compare::read_tables_any(opt->tables);
    const common::DirectoryLock lock(opt->out);  // one run per directory (a second one exits 2)
    std::vector<compare::ReportSection> sections;
    nlohmann::json extra = nlohmann::json::object();
    auto add = [&](const compare::ExtraOutputs& e) {
      sections.insert(sections.end(), e.sections.begin(), e.sections.end());
      extra.update(e.json);
    };
    if (opt->simulate) add(compare::simulated_tests(opt->tables, tables, opt->out, global.quiet));
    if (opt->speed_study) add(compare::speed_study(opt->tables, tables, opt->out, global.quiet));
    const auto j = compare::write_compare_outputs(opt->out, opt->tables, tables, opt->data, sections, extra);
    if (global.quiet) return;
    for (const auto& c : j["comparisons"]) {
      const std::string u = c["dataset"]["y_unit"];
      std::cout << "compare: " << c["dataset"]["name"].get<std::string>() << ": RMS "
                << compare::fmt(c["summary"]["rms_" + u].get<double>(), 3) << " " << u << ", max "
                << compare::fmt(c["summary"]["max_abs_" + u].get<double>(), 3) << " " << u;
      if (c["lab_spread"]["available"].get<bool>())
        std::cout << ", inside lab spread "
                  << compare::fmt(100 * c["lab_spread"]["fraction_inside"].get<double>(), 3) << " %";
      std::cout << "\n";
    }
    if (extra.contains("simulated_picture_frame"))
      std::cout << "compare: simulated picture frame: RMS "
                << compare::fmt(extra["simulated_picture_frame"]["summary"]["rms_N/mm"].get<double>(), 3)
                << " N/mm against cao2008; against its own input "
                << compare::fmt(100 * extra["simulated_picture_frame"]["max_rel_error_vs_input_5_55_deg"].get<double>(), 3)
                << " % (5-55 deg)\n";
    if (extra.contains("bias_extension_zone_c"))
      std::cout << "compare: bias extension zone C "
                << compare::fmt(extra["bias_extension_zone_c"]["zone_c_mean_shear_angle_deg"].get<double>(), 4)
                << " deg, ideal " << compare::fmt(extra["bias_extension_zone_c"]["ideal_shear_angle_deg"].get<double>(), 4)
                << " deg\n";
    std::cout << "compare: -> " << opt->out << "/report.html, " << opt->out << "/compare.json\n";
  });
}

}  // namespace wovenform::pipelines
