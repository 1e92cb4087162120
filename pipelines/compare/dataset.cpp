#include "pipelines/compare/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/errors.hpp"
#include "common/table1d.hpp"

namespace wovenform::pipelines::compare {
namespace {

const char* const cao2008_citation =
    "J. Cao, R. Akkerman, P. Boisse, J. Chen et al., \"Characterization of mechanical behavior of "
    "woven fabrics: Experimental methods and benchmark results\", Composites Part A 39 (2008) "
    "1037-1053, doi:10.1016/j.compositesa.2008.02.016. Twintex glass/PP fabrics; curves "
    "digitized from the PDF's vector plots (data/experiments/cao2008/README.md).";

const char* const note_smoothed =
    "The authors smoothed the force data before plotting; points come from the plotted lines.";
const char* const note_clip_fig28 =
    "The figure clips at 0.30 N/mm: LMSP, UML and UN leave the plot at about 48 deg, HKUST at "
    "52.8 deg; UT ends at 34.1 deg (wrinkling), KUL at 44.2 deg. Above the clip use "
    "cao2008/pf_plain_normalized_from_fig22.";
const char* const note_hkust =
    "HKUST is noisy and slightly negative below about 12 deg; the negative part is clipped in the "
    "figure and those frame_clip rows are dropped.";
const char* const note_be_doubt =
    "Doubt (README, consistency_checks.md section 3): Eq. 13 + Eq. 18 applied to the published "
    "force-displacement curves (Figs 38, 41, 43) give values 2-5 times lower than the published "
    "normalized curves (Figs 39, 42, 44); the cause is not known. Use either as published, do not expect one to "
    "follow from the other.";

struct Entry {
  const char* name;
  const char* file;  ///< relative to the experiments directory
  const char* title;
  const char* test_filter;  ///< rows with this `test` only ("" = all)
  Quantity quantity;
  double x_uncertainty, y_uncertainty;  ///< half drawn line width in data units (README table)
  std::vector<std::string> notes;
};

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = {
      {"cao2008/pf_plain_normalized", "cao2008/fig28_pf_plain_normalized_eq10.csv",
       "Cao et al. 2008, Fig. 28: picture frame, plain weave, normalized shear force (Eq. 10)",
       "picture_frame", Quantity::normalized_shear_force, 0.29, 0.0022,
       {note_clip_fig28, note_hkust, note_smoothed}},
      {"cao2008/pf_plain_normalized_from_fig22", "cao2008/derived_fig22_converted_with_eq10.csv",
       "Cao et al. 2008, Fig. 22 x L_frame/L_fabric^2 (Table 3): picture frame, plain weave, "
       "normalized shear force to 68 deg (derived, not a published curve)",
       "picture_frame", Quantity::normalized_shear_force, 0.363, 0.0095,
       {"Derived, not published: the shear force Fs of Fig. 22 (N) times L_frame/L_fabric^2 of "
        "Table 3, the Eq. 10 factor verified between Figs 24 and 28 to 1.000 +- 0.007. The y "
        "uncertainty given is the 0.86 N half line width of Fig. 22 times the largest factor.",
        note_hkust, note_smoothed}},
      {"cao2008/be_plain_normalized", "cao2008/fig39_be_plain_normalized_eq18.csv",
       "Cao et al. 2008, Fig. 39: bias extension, plain weave, normalized shear force (Eq. 18)",
       "bias_extension", Quantity::normalized_shear_force, 0.212, 0.0016,
       {note_be_doubt, note_smoothed}},
      {"cao2008/pf_plain_normalized_fig45", "cao2008/fig45_pf_vs_be_plain_normalized.csv",
       "Cao et al. 2008, Fig. 45 (picture-frame curves): plain weave, normalized shear force "
       "(Eq. 10), denser sampling than Fig. 28",
       "picture_frame", Quantity::normalized_shear_force, 0.127, 0.00096,
       {note_clip_fig28, note_hkust, note_smoothed}},
      {"cao2008/be_plain_normalized_fig45", "cao2008/fig45_pf_vs_be_plain_normalized.csv",
       "Cao et al. 2008, Fig. 45 (bias-extension curves): plain weave, normalized shear force "
       "(Eq. 18)",
       "bias_extension", Quantity::normalized_shear_force, 0.127, 0.00096,
       {note_be_doubt, note_smoothed}},
      {"cao2008/pf_unbalanced_twill_normalized", "cao2008/fig30_pf_unbalanced_twill_normalized_eq10.csv",
       "Cao et al. 2008, Fig. 30: picture frame, unbalanced 2/2 twill, normalized shear force "
       "(Eq. 10)",
       "picture_frame", Quantity::normalized_shear_force, 0.185, 0.0014, {note_smoothed}},
      {"cao2008/be_unbalanced_twill_normalized", "cao2008/fig44_be_unbalanced_twill_normalized_eq18.csv",
       "Cao et al. 2008, Fig. 44: bias extension, unbalanced 2/2 twill, normalized shear force "
       "(Eq. 18)",
       "bias_extension", Quantity::normalized_shear_force, 0.225, 0.0017,
       {note_be_doubt, note_smoothed}},
      {"cao2008/be_plain_force_displacement", "cao2008/fig38_be_plain_force_displacement.csv",
       "Cao et al. 2008, Fig. 38: bias extension, plain weave, force against crosshead "
       "displacement, per specimen W x H",
       "bias_extension", Quantity::force_displacement, 0.633, 0.51,
       {note_be_doubt,
        "The model curve from tables alone uses the ideal three-zone kinematics (Eqs. 13-15: "
        "inextensible yarns, no slip); a simulated test departs from it."}},
  };
  return entries;
}

/// Tolerated back-step in x along a series (dash renderer; largest in the Cao files is 0.025).
constexpr double backstep_tolerance = 0.05;

int column_index(const common::CsvTable& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  return it == t.columns.end() ? -1 : static_cast<int>(it - t.columns.begin());
}

int require_column(const common::CsvTable& t, const std::string& name, const std::string& file,
                   const std::string& expected) {
  const int i = column_index(t, name);
  if (i < 0) {
    std::string have;
    for (const auto& c : t.columns) have += (have.empty() ? "" : ",") + c;
    throw common::InputError(file, "line 1 (header)", "columns " + have,
                             "a column '" + name + "' (" + expected + ")");
  }
  return i;
}

double parse_number(const std::string& text, const std::string& file, int line,
                    const std::string& column) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  const char* rest = end;
  const bool whole = end != begin && std::all_of(rest, begin + text.size(), [](char c) {
    return c == ' ' || c == '\t';
  });
  if (!whole || !std::isfinite(v))
    throw common::InputError(file, "line " + std::to_string(line) + ", column " + column,
                             "'" + text + "'", "a finite number");
  return v;
}

struct Point {
  double order, x, y;
  int line;
};

}  // namespace

std::vector<std::string> dataset_names() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.emplace_back(e.name);
  return names;
}

bool interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x,
                 double max_gap, double& y) {
  if (xs.empty() || x < xs.front() || x > xs.back()) return false;
  auto hi = std::upper_bound(xs.begin(), xs.end(), x);
  if (hi == xs.end()) {  // x == xs.back()
    y = ys.back();
    return true;
  }
  if (hi == xs.begin()) return false;
  const auto i = static_cast<std::size_t>(hi - xs.begin());
  const double x0 = xs[i - 1], x1 = xs[i];
  if (x1 - x0 > max_gap) return false;
  const double t = x1 > x0 ? (x - x0) / (x1 - x0) : 1.0;
  y = ys[i - 1] + t * (ys[i] - ys[i - 1]);
  return true;
}

Dataset load_dataset(const std::string& name_or_path, const std::string& experiments_dir) {
  Dataset d;
  const Entry* entry = nullptr;
  for (const auto& e : registry())
    if (name_or_path == e.name) entry = &e;
  const std::string dir =
      experiments_dir.empty() ? common::data_dir() + "/experiments" : experiments_dir;
  if (entry) {
    d.name = entry->name;
    d.file = dir + "/" + entry->file;
    d.title = entry->title;
    d.citation = cao2008_citation;
    d.test = entry->test_filter;
    d.quantity = entry->quantity;
    d.x_uncertainty = entry->x_uncertainty;
    d.y_uncertainty = entry->y_uncertainty;
    d.notes = entry->notes;
  } else if (std::error_code ec; std::filesystem::is_regular_file(name_or_path, ec)) {
    d.name = name_or_path;
    d.file = name_or_path;
    d.title = "user data " + name_or_path;
  } else {
    std::string names;
    for (const auto& n : dataset_names()) names += (names.empty() ? "" : ", ") + n;
    throw common::InputError(name_or_path, "--data", "'" + name_or_path + "' (no such dataset or file)",
                             "one of " + names + ", or a CSV file");
  }

  const auto table = common::read_csv(d.file);
  const std::string& file = d.file;
  if (!entry) {  // a user file: the x column says what it is
    if (column_index(table, "shear_angle_deg") >= 0)
      d.quantity = Quantity::normalized_shear_force;
    else if (column_index(table, "displacement_mm") >= 0)
      d.quantity = Quantity::force_displacement;
    else
      require_column(table, "shear_angle_deg", file,
                     "shear angle in degrees, or displacement_mm for force-displacement data");
  }
  if (d.quantity == Quantity::normalized_shear_force) {
    d.x_column = "shear_angle_deg";
    d.x_unit = "deg";
    d.y_quantity = "normalized shear force";
    d.y_unit = "N/mm";
    d.max_gap = 3.0;
  } else {
    d.x_column = "displacement_mm";
    d.x_unit = "mm";
    d.y_quantity = "force";
    d.y_unit = "N";
    d.max_gap = 3.0;
  }
  const int ix = require_column(table, d.x_column, file, d.x_unit);
  const int iy = require_column(table, "value", file, d.y_quantity + " [" + d.y_unit + "]");
  const int iu = require_column(table, "unit", file, "the unit of value, '" + d.y_unit + "'");
  const int il = require_column(table, "legend_label", file, "the series name");
  const int ig = column_index(table, "group");
  const int iv = column_index(table, "variant");
  const int ip = column_index(table, "point_type");
  const int io = column_index(table, "point_index");
  const int it = column_index(table, "test");
  const int iw = column_index(table, "specimen_width_mm");
  const int ih = column_index(table, "specimen_length_mm");
  if (d.quantity == Quantity::force_displacement && (iw < 0 || ih < 0))
    require_column(table, iw < 0 ? "specimen_width_mm" : "specimen_length_mm", file,
                   "bias-extension specimen size, needed for the force-displacement model");

  std::vector<std::string> order;  // series in order of first appearance
  std::map<std::string, std::vector<Point>> points;
  std::map<std::string, Curve> meta;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const int line = static_cast<int>(r) + 2;
    if (it >= 0 && !d.test.empty() && row[it] != d.test) continue;
    if (ip >= 0 && row[ip] == "frame_clip") {
      ++d.dropped_frame_clip;
      continue;
    }
    const std::string& label = row[il];
    if (label.empty())
      throw common::InputError(file, "line " + std::to_string(line) + ", column legend_label",
                               "''", "a series name");
    if (row[iu] != d.y_unit)
      throw common::InputError(file, "line " + std::to_string(line) + ", column unit",
                               "'" + row[iu] + "'",
                               "'" + d.y_unit + "' (" + d.y_quantity + " against " + d.x_column + ")");
    Point p;
    p.x = parse_number(row[ix], file, line, d.x_column);
    p.y = parse_number(row[iy], file, line, "value");
    p.order = io >= 0 ? parse_number(row[io], file, line, "point_index") : static_cast<double>(r);
    p.line = line;
    if (d.quantity == Quantity::normalized_shear_force && (p.x <= -90 || p.x >= 90))
      throw common::InputError(file, "line " + std::to_string(line) + ", column " + d.x_column,
                               common::to_string_g(p.x), "a shear angle in degrees in (-90, 90)");
    if (!points.count(label)) {
      order.push_back(label);
      Curve c;
      c.label = label;
      c.group = ig >= 0 && !row[ig].empty() ? row[ig] : label;
      c.variant = iv >= 0 ? row[iv] : "";
      if (iw >= 0 && ih >= 0 && d.quantity == Quantity::force_displacement) {
        c.width_mm = parse_number(row[iw], file, line, "specimen_width_mm");
        c.length_mm = parse_number(row[ih], file, line, "specimen_length_mm");
        if (c.width_mm <= 0 || c.length_mm < 2 * c.width_mm)
          throw common::InputError(file, "line " + std::to_string(line) + ", columns specimen_*_mm",
                                   common::to_string_g(c.width_mm) + " x " +
                                       common::to_string_g(c.length_mm),
                                   "W > 0 and H >= 2 W (bias extension: three zones)");
      }
      meta[label] = c;
    }
    points[label].push_back(p);
  }
  for (const auto& label : order) {
    auto& pts = points[label];
    std::stable_sort(pts.begin(), pts.end(),
                     [](const Point& a, const Point& b) { return a.order < b.order; });
    for (std::size_t i = 1; i < pts.size(); ++i)
      if (pts[i].x < pts[i - 1].x - backstep_tolerance)
        throw common::InputError(
            file, "line " + std::to_string(pts[i].line) + ", column " + d.x_column,
            common::to_string_g(pts[i].x),
            "x sorted increasing along series '" + label + "' (previous point, line " +
                std::to_string(pts[i - 1].line) + ", has " + common::to_string_g(pts[i - 1].x) +
                "; back-steps up to " + common::to_string_g(backstep_tolerance) + " are tolerated)");
    std::stable_sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    if (pts.size() < 2)
      throw common::InputError(file, "series '" + label + "'",
                               std::to_string(pts.size()) + " point(s) after dropping frame clips",
                               "at least 2 points");
    Curve c = meta[label];
    for (const auto& p : pts) {
      c.x.push_back(p.x);
      c.y.push_back(p.y);
    }
    d.curves.push_back(std::move(c));
  }
  if (d.curves.empty())
    throw common::InputError(file, d.test.empty() ? "/" : "column test", "no data rows",
                             "at least one series" +
                                 (d.test.empty() ? std::string() : " with test = " + d.test));
  return d;
}

}  // namespace wovenform::pipelines::compare
