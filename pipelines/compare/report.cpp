#include "pipelines/compare/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/errors.hpp"
#include "common/table_file.hpp"
#include "pipelines/compare/svg_plot.hpp"

namespace wovenform::pipelines::compare {
namespace {

std::string x_axis_label(const Comparison& c) {
  return c.quantity == Quantity::normalized_shear_force ? "shear angle [deg]"
                                                        : "crosshead displacement [mm]";
}

std::string y_axis_label(const Comparison& c) {
  return c.y_quantity + " [" + c.y_unit + "]";
}

nlohmann::json curve_json(const std::vector<double>& x, const std::vector<double>& y) {
  return {{"x", x}, {"y", y}};
}

}  // namespace

std::string fmt(double v, int digits) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

nlohmann::json comparison_json(const Comparison& c, const Dataset& d) {
  using nlohmann::json;
  json j;
  j["dataset"] = {{"name", d.name},
                  {"file", d.file},
                  {"title", d.title},
                  {"citation", d.citation},
                  {"test", d.test},
                  {"x_column", d.x_column},
                  {"x_unit", d.x_unit},
                  {"y_quantity", d.y_quantity},
                  {"y_unit", d.y_unit},
                  {"x_uncertainty", d.x_uncertainty},
                  {"y_uncertainty", d.y_uncertainty},
                  {"frame_clip_rows_dropped", d.dropped_frame_clip},
                  {"notes", d.notes}};
  j["model"] = c.model_label;
  j["method"] =
      "errors are model - measured on a uniform grid of " + fmt(comparison_step) + " " + c.x_unit +
      " over each curve's common range with the model; linear interpolation, none across gaps > " +
      fmt(d.max_gap) + " " + c.x_unit +
      "; rms over curves = sqrt(mean of the curves' rms^2); the laboratory spread is [min, max] "
      "of the curves where >= 2 laboratories cover the angle";
  json curves = json::array();
  for (std::size_t i = 0; i < c.curves.size(); ++i) {
    const auto& e = c.curves[i];
    json jc = {{"label", e.label}, {"group", e.group}, {"overlap", e.overlap}};
    if (e.overlap) {
      const std::string u = c.y_unit;
      jc["common_range_" + c.x_unit] = {e.x_min, e.x_max};
      jc["n_grid_points"] = e.n;
      jc["rms_" + u] = e.rms;
      jc["max_abs_" + u] = e.max_abs;
      jc["x_at_max_" + c.x_unit] = e.x_at_max;
      jc["mean_" + u] = e.mean;
      jc["rms_relative"] = e.rms_relative;
    }
    if (c.models.size() > 1) jc["model_curve"] = c.models[c.model_of_curve[i]].label;
    curves.push_back(jc);
  }
  j["curves"] = curves;
  j["summary"] = {{"curves", c.curves.size()},
                  {"curves_overlapping", c.n_overlapping},
                  {"rms_" + c.y_unit, c.rms},
                  {"max_abs_" + c.y_unit, c.max_abs},
                  {"max_abs_curve", c.max_abs_curve}};
  if (c.spread.available) {
    j["lab_spread"] = {{"available", true},
                       {"range_" + c.x_unit, {c.spread.x.front(), c.spread.x.back()}},
                       {"grid_points", c.spread.x.size()},
                       {"points_inside", c.spread.n_inside},
                       {"fraction_inside", c.spread.fraction_inside}};
  } else {
    j["lab_spread"] = {{"available", false}, {"reason", c.spread.reason}};
  }
  json models = json::array();
  for (const auto& m : c.models) models.push_back({{"label", m.label}, {"curve", curve_json(m.x, m.y)}});
  j["model_curves"] = models;
  return j;
}

std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream o;
  o << "<table><tr>";
  for (const auto& h : header) o << "<th>" << xml_escape(h) << "</th>";
  o << "</tr>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (const auto& v : r) o << "<td>" << xml_escape(v) << "</td>";
    o << "</tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

ReportSection comparison_section(const Comparison& c, const Dataset& d, const std::string& title) {
  std::ostringstream o;
  std::set<std::string> labs;
  for (const auto& curve : d.curves) labs.insert(curve.group);
  // Summary in words.
  o << "<p class=\"summary\">" << xml_escape(c.model_label) << " against " << d.curves.size()
    << " measured curves from " << labs.size() << " laboratories (" << xml_escape(d.title)
    << "). Over the common range: RMS error <b>" << fmt(c.rms, 3) << " " << c.y_unit
    << "</b>, largest error <b>" << fmt(c.max_abs, 3) << " " << c.y_unit << "</b> ("
    << xml_escape(c.max_abs_curve) << "). ";
  if (c.spread.available)
    o << "The model lies inside the spread between laboratories at <b>"
      << fmt(100 * c.spread.fraction_inside, 3) << " %</b> of the angles from "
      << fmt(c.spread.x.front(), 3) << " to " << fmt(c.spread.x.back(), 3) << " " << c.x_unit
      << " where at least two laboratories measured.";
  else
    o << "Laboratory spread: not available (" << xml_escape(c.spread.reason) << ").";
  o << "</p>\n";

  // Plot 1: measured, spread band, model.
  SvgPlot p;
  p.title = d.title.substr(0, d.title.find(':'));
  p.x_label = x_axis_label(c);
  p.y_label = y_axis_label(c);
  double y_meas_max = 0, x_meas_max = 0;
  for (const auto& curve : d.curves) {
    y_meas_max = std::max(y_meas_max, *std::max_element(curve.y.begin(), curve.y.end()));
    x_meas_max = std::max(x_meas_max, curve.x.back());
  }
  if (c.spread.available)
    p.bands.push_back({"spread between labs", c.spread.x, c.spread.lo, c.spread.hi, "#9a9a9a",
                       1.5 * comparison_step});
  for (std::size_t i = 0; i < d.curves.size(); ++i) {
    SvgSeries s = line_series(d.curves[i].label, d.curves[i].x, d.curves[i].y, palette(static_cast<int>(i)), 1.2);
    s.max_gap = d.max_gap;
    p.series.push_back(s);
  }
  double y_model_max = 0;
  for (std::size_t k = 0; k < c.models.size(); ++k) {
    const auto& m = c.models[k];
    for (std::size_t i = 0; i < m.x.size(); ++i)
      if (m.x[i] <= 1.1 * x_meas_max) y_model_max = std::max(y_model_max, m.y[i]);
    std::vector<double> mx, my;  // the model as far as the measurements go, and 10 % beyond
    for (std::size_t i = 0; i < m.x.size() && m.x[i] <= 1.1 * x_meas_max; ++i) {
      mx.push_back(m.x[i]);
      my.push_back(m.y[i]);
    }
    SvgSeries s = line_series(c.models.size() == 1 ? c.model_label : "", mx, my, "#000000", 2.6);
    if (c.models.size() > 1) {  // one model per specimen: its colour, dashed
      const auto it = std::find(c.model_of_curve.begin(), c.model_of_curve.end(), static_cast<int>(k));
      s.color = palette(static_cast<int>(it - c.model_of_curve.begin()));
      s.width = 2.0;
      s.dash = "7,4";
    }
    p.series.push_back(s);
  }
  if (c.models.size() > 1)
    p.series.push_back(line_series("model (dashed)", {}, {}, "#000000", 2.0, "7,4"));
  if (y_model_max > 1.5 * y_meas_max) p.y_max = 1.5 * y_meas_max;
  o << "<figure>" << p.render() << "<figcaption>Measured curves (thin), " << xml_escape(c.model_label)
    << " (thick black" << (c.models.size() > 1 ? "; dashed, one per specimen size" : "") << ")"
    << (c.spread.available ? ", and the band between the laboratories' lowest and highest curve" : "")
    << ". Frame-clipped points are dropped; lines are broken across gaps wider than "
    << fmt(d.max_gap) << " " << c.x_unit << "."
    << (y_model_max > 1.5 * y_meas_max ? " The model continues above the top of the plot." : "")
    << "</figcaption></figure>\n";

  // Plot 2: model - measured.
  SvgPlot q;
  q.title = "model - measured";
  q.x_label = x_axis_label(c);
  q.y_label = "model - measured [" + c.y_unit + "]";
  for (std::size_t i = 0; i < d.curves.size(); ++i) {
    const auto& e = c.curves[i];
    if (!e.overlap) continue;
    const auto& m = c.models[c.model_of_curve[i]];
    SvgSeries s = line_series(d.curves[i].label, {}, {}, palette(static_cast<int>(i)), 1.2);
    s.max_gap = 1.5 * comparison_step;
    for (double x = e.x_min; x <= e.x_max + 1e-9; x += comparison_step) {
      double ym = 0, yr = 0;
      if (!interpolate(d.curves[i].x, d.curves[i].y, x, d.max_gap, yr)) continue;
      if (!interpolate(m.x, m.y, x, std::numeric_limits<double>::infinity(), ym)) continue;
      s.x.push_back(x);
      s.y.push_back(ym - yr);
    }
    q.series.push_back(s);
  }
  q.series.push_back(line_series("zero", {0, x_meas_max}, {0, 0}, "#000000", 0.8, "3,3"));
  o << "<figure>" << q.render(820, 340)
    << "<figcaption>Model minus measurement on each curve's common range (positive: the model is "
       "stiffer).</figcaption></figure>\n";

  // Table.
  std::vector<std::vector<std::string>> rows;
  for (const auto& e : c.curves) {
    if (!e.overlap) {
      rows.push_back({e.label, e.group, "no common range", "", "", "", "", "", ""});
      continue;
    }
    rows.push_back({e.label, e.group, fmt(e.x_min, 3) + " - " + fmt(e.x_max, 3), std::to_string(e.n),
                    fmt(e.rms, 3), fmt(e.max_abs, 3), fmt(e.x_at_max, 3), fmt(e.mean, 3),
                    fmt(100 * e.rms_relative, 3)});
  }
  rows.push_back({"all curves", "", "", "", fmt(c.rms, 3), fmt(c.max_abs, 3), "", "", ""});
  o << html_table({"curve", "laboratory", "common range [" + c.x_unit + "]", "grid points",
                   "RMS [" + c.y_unit + "]", "max |error| [" + c.y_unit + "]",
                   "at [" + c.x_unit + "]", "mean error [" + c.y_unit + "]", "RMS / RMS measured [%]"},
                  rows);

  // Provenance.
  o << "<details open><summary>About the data</summary><ul>"
    << "<li>" << xml_escape(d.title) << "</li>";
  if (!d.citation.empty()) o << "<li>" << xml_escape(d.citation) << "</li>";
  o << "<li>File: <code>" << xml_escape(d.file) << "</code>; " << d.dropped_frame_clip
    << " frame-clipped rows dropped.</li>";
  if (d.x_uncertainty > 0)
    o << "<li>Reading uncertainty (half the drawn line width): &#177;" << fmt(d.x_uncertainty, 3) << " "
      << d.x_unit << ", &#177;" << fmt(d.y_uncertainty, 3) << " " << d.y_unit
      << "; the extraction itself is about 20 times finer.</li>";
  for (const auto& n : d.notes) o << "<li>" << xml_escape(n) << "</li>";
  o << "</ul></details>\n";
  return {title, o.str()};
}

ReportSection tension_section(const common::MaterialTables& t) {
  std::ostringstream o;
  o << "<p><b>No measurement to compare with.</b> Cao et al. 2008 report shear tests only, and no "
       "biaxial-tension data of these fabrics from a citable source are stored "
       "(data/experiments/cao2008/README.md). The curves below are the tables' own warp tension "
       "per yarn, for a reader to judge; they are not validated here.</p>\n";
  SvgPlot p;
  p.title = "warp yarn tension from the tables (model only)";
  p.x_label = "warp log strain eps11 [-]";
  p.y_label = "tension T11 [N per yarn]";
  int i = 0;
  for (double k : {0.0, 0.5, 1.0}) {
    const auto m = model_warp_tension(t, k);
    const char* dash = i == 0 ? "" : (i == 1 ? "9,5" : "2,4");  // coinciding curves stay visible
    p.series.push_back(line_series("eps22 = " + fmt(k, 2) + " eps11", m.x, m.y, palette(i), 1.8, dash));
    ++i;
  }
  o << "<figure>" << p.render(820, 380)
    << "<figcaption>T11(eps11, eps22 = k eps11) from the tables, warp spacing p1 = "
    << fmt(t.warp_spacing_mm) << " mm, weft spacing p2 = " << fmt(t.weft_spacing_mm)
    << " mm.</figcaption></figure>\n";
  return {"Yarn tension (biaxial): model only", o.str()};
}

void write_report_html(const std::string& path, const std::string& title,
                       const std::string& intro_html, const std::vector<ReportSection>& sections) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << xml_escape(title)
    << "</title>\n<style>body{font-family:DejaVu Sans,Arial,sans-serif;max-width:880px;margin:2em "
       "auto;color:#222;line-height:1.4}table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
       "th,td{border:1px solid #bbb;padding:3px 6px;text-align:right}th{background:#f0f0f0}"
       "td:first-child,td:nth-child(2){text-align:left}figure{margin:1em 0}figcaption{font-size:"
       "0.85em;color:#444}h2{border-bottom:1px solid #ccc;margin-top:2em}.summary{background:#f6f8fa;"
       "padding:0.6em}code{font-size:0.9em}</style></head><body>\n<h1>"
    << xml_escape(title) << "</h1>\n" << intro_html << "\n";
  if (sections.size() > 1) {
    o << "<ol>";
    for (std::size_t i = 0; i < sections.size(); ++i)
      o << "<li><a href=\"#s" << i << "\">" << xml_escape(sections[i].title) << "</a></li>";
    o << "</ol>\n";
  }
  for (std::size_t i = 0; i < sections.size(); ++i)
    o << "<h2 id=\"s" << i << "\">" << xml_escape(sections[i].title) << "</h2>\n" << sections[i].html;
  o << "</body></html>\n";
  common::write_text_atomic(path, o.str());
}

common::MaterialTables read_tables_any(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) return common::read_tables_csv(path);
  if (fs::is_regular_file(path) && fs::path(path).extension() == ".h5") return common::read_tables_h5(path);
  throw common::InputError(path, "TABLES", fs::exists(path) ? "'" + path + "'" : "no such file or directory",
                           "a tables .h5 file or a CSV table directory (tension.csv, shear.csv, tables.json)");
}

nlohmann::json write_compare_outputs(const std::string& dir, const std::string& tables_source,
                                     const common::MaterialTables& t,
                                     const std::vector<std::string>& dataset_names,
                                     const std::vector<ReportSection>& extra_sections,
                                     const nlohmann::json& extra_json) {
  using nlohmann::json;
  json j;
  j["tables"] = {{"source", tables_source},
                 {"warp_spacing_mm", t.warp_spacing_mm},
                 {"weft_spacing_mm", t.weft_spacing_mm},
                 {"shear_range_deg", {t.c_Nmm.x0() * 180 / 3.141592653589793, t.c_Nmm.x_last() * 180 / 3.141592653589793}},
                 {"provenance", t.provenance}};
  j["comparisons"] = json::array();
  std::vector<ReportSection> sections;
  std::ostringstream summary;
  summary << "<table><tr><th>dataset</th><th>RMS error</th><th>max error</th><th>inside lab spread</th></tr>";
  for (const auto& name : dataset_names) {
    const auto d = load_dataset(name);
    const auto c = compare_tables(t, d, "tables (" + std::filesystem::path(tables_source).filename().string() + ")");
    j["comparisons"].push_back(comparison_json(c, d));
    sections.push_back(comparison_section(c, d, "Tables against " + d.name));
    summary << "<tr><td>" << xml_escape(d.name) << "</td><td>" << fmt(c.rms, 3) << " " << c.y_unit << "</td><td>"
            << fmt(c.max_abs, 3) << " " << c.y_unit << "</td><td>"
            << (c.spread.available ? fmt(100 * c.spread.fraction_inside, 3) + " %" : std::string("n/a"))
            << "</td></tr>";
  }
  summary << "</table>\n";
  sections.push_back(tension_section(t));
  for (const auto& s : extra_sections) sections.push_back(s);
  for (const auto& [k, v] : extra_json.items()) j[k] = v;
  std::ostringstream provenance;
  provenance << "<p>Where the tables come from (their provenance, as stored with them). If they were "
                "fitted to the same measurements, agreement here shows the fit, not a prediction.</p><ul>";
  for (const auto& [k, v] : t.provenance)
    provenance << "<li><b>" << xml_escape(k) << "</b>: " << xml_escape(v) << "</li>";
  provenance << "</ul>\n";
  std::filesystem::create_directories(dir);
  const std::string intro =
      "<p>Model predictions of <code>" + xml_escape(tables_source) +
      "</code> beside measurements, on the same quantity. Shear: the tables' couple per cell C(gamma) "
      "is turned into the normalized shear force of Cao et al. 2008, F_norm = C / (p1 p2 cos gamma) "
      "[N/mm] (FORMULATION.md section 1). Errors are model minus measured.</p>\n" + summary.str() +
      provenance.str();
  write_report_html(dir + "/report.html", "wovenform: model against experiments", intro, sections);
  common::write_text_atomic(dir + "/compare.json", j.dump(2) + "\n");
  return j;
}

}  // namespace wovenform::pipelines::compare
