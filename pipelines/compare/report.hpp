#pragma once
/// compare.json and report.html: what a user reads after `wovenform compare` (and, later, after
/// `wovenform run`, whose simulated tests and speed-against-error study add their own sections).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/material_tables.hpp"
#include "pipelines/compare/comparison.hpp"
#include "pipelines/compare/dataset.hpp"

namespace wovenform::pipelines::compare {

/// Everything of one comparison: dataset provenance, per-curve errors, totals, spread.
nlohmann::json comparison_json(const Comparison& c, const Dataset& d);

/// One part of report.html; `html` is a fragment (paragraphs, tables, inline <svg>).
struct ReportSection {
  std::string title;
  std::string html;
};

/// A comparison as a report section: summary sentence, model and measured curves with the
/// laboratory spread, model - measured against x, the error table, the dataset's provenance.
ReportSection comparison_section(const Comparison& c, const Dataset& d, const std::string& title);

/// The tables' yarn tension (T11 along eps22 = k eps11, k = 0, 0.5, 1) with the statement that
/// no biaxial-tension measurement is stored to compare it with.
ReportSection tension_section(const common::MaterialTables& t);

/// A table as HTML (header row, then rows; cells are escaped).
std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows);

/// Writes a self-contained HTML page (inline CSS and SVG), atomically.
void write_report_html(const std::string& path, const std::string& title,
                       const std::string& intro_html, const std::vector<ReportSection>& sections);

/// TABLES for `wovenform compare`: a .h5 file (common::read_tables_h5) or a CSV table directory
/// (common::read_tables_csv); InputError otherwise.
common::MaterialTables read_tables_any(const std::string& path);

/// The work of `wovenform compare` (and the end of `wovenform run`): the tables against each
/// dataset, then `extra_sections` (simulated tests, speed against error) appended to the report
/// and `extra_json` merged into compare.json. Writes dir/compare.json and dir/report.html
/// (atomically; dir is created). Returns compare.json's content.
nlohmann::json write_compare_outputs(const std::string& dir, const std::string& tables_source,
                                     const common::MaterialTables& t,
                                     const std::vector<std::string>& dataset_names,
                                     const std::vector<ReportSection>& extra_sections = {},
                                     const nlohmann::json& extra_json = nlohmann::json::object());

/// "%.4g"
std::string fmt(double v, int digits = 4);

}  // namespace wovenform::pipelines::compare
