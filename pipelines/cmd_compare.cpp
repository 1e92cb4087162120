/// `wovenform compare TABLES --data DATASET [--data ...] [-o DIR]`: the tables' predictions beside
/// stored measurements (data/experiments); writes DIR/compare.json and DIR/report.html.
#include <iostream>
#include <memory>

#include "pipelines/commands.hpp"
#include "pipelines/compare/dataset.hpp"
#include "pipelines/compare/report.hpp"

namespace wovenform::pipelines {

void add_compare_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string tables, out = "out/compare";
    std::vector<std::string> data;
  };
  auto opt = std::make_shared<Options>();
  std::string names;
  for (const auto& n : compare::dataset_names()) names += "\n  " + n;
  auto* cmd = app.add_subcommand("compare", "model tables against stored experiments (report.html, compare.json)");
  cmd->add_option("tables", opt->tables, "material tables: a .h5 file or a CSV table directory")->required();
  cmd->add_option("--data", opt->data,
                  "dataset name or CSV file (repeatable); names:" + names)
      ->required();
  cmd->add_option("-o,--out", opt->out, "output directory (default out/compare)");
  cmd->callback([opt, &global] {
    const auto tables = compare::read_tables_any(opt->tables);
    const auto j = compare::write_compare_outputs(opt->out, opt->tables, tables, opt->data);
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
    std::cout << "compare: -> " << opt->out << "/report.html, " << opt->out << "/compare.json\n";
  });
}

}  // namespace wovenform::pipelines
