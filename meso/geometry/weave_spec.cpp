#include "meso/geometry/weave_spec.hpp"

#include <cmath>
#include <sstream>

#include "common/config.hpp"
#include "common/errors.hpp"

namespace wovenform::meso {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

SectionShape shape_from(const std::string& s) {
  if (s == "ellipse") return SectionShape::ellipse;
  if (s == "power_ellipse") return SectionShape::power_ellipse;
  return SectionShape::lenticular;  // the schema admits only the three names
}

YarnFamilySpec family_from(const nlohmann::json& j) {
  YarnFamilySpec f;
  f.spacing_mm = j.at("spacing_mm").get<double>();
  f.width_mm = j.at("width_mm").get<double>();
  f.thickness_mm = j.at("thickness_mm").get<double>();
  f.shape = shape_from(j.value("section", std::string("lenticular")));
  f.power = j.value("power", 0.5);
  return f;
}

int round_even(double x, int lo) { return std::max(lo, 2 * static_cast<int>(std::lround(x / 2))); }

}  // namespace

const char* to_string(SectionShape s) {
  switch (s) {
    case SectionShape::lenticular: return "lenticular";
    case SectionShape::ellipse: return "ellipse";
    case SectionShape::power_ellipse: return "power_ellipse";
  }
  return "?";
}

const char* to_string(SectionFit f) {
  switch (f) {
    case SectionFit::none: return "none";
    case SectionFit::thickness: return "thickness";
    case SectionFit::flatten: return "flatten";
  }
  return "?";
}

WeaveSpec weave_from_json(const nlohmann::json& doc, const std::string& file) {
  WeaveSpec s;
  s.name = doc.at("name").get<std::string>();
  const auto& rows = doc.at("pattern");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != rows[0].size())
      throw common::InputError(file, "/pattern/" + std::to_string(i),
                               std::to_string(rows[i].size()) + " columns",
                               std::to_string(rows[0].size()) + " columns like row 0");
    std::vector<bool> row;
    for (const auto& v : rows[i]) row.push_back(v.get<int>() == 1);
    s.pattern.push_back(row);
  }
  s.warp = family_from(doc.at("warp"));
  s.weft = family_from(doc.at("weft"));
  s.fibre_volume_fraction = doc.value("fibre_volume_fraction", 0.6);
  s.gap_mm = doc.value("gap_mm", 0.01);
  const std::string fit = doc.value("section_fit", std::string("none"));
  s.section_fit = fit == "thickness" ? SectionFit::thickness
                  : fit == "flatten" ? SectionFit::flatten
                                     : SectionFit::none;  // the schema admits only the three
  if (doc.contains("mesh")) {
    const auto& m = doc["mesh"];
    s.mesh.elements_width = m.value("elements_width", 8);
    s.mesh.elements_thickness = m.value("elements_thickness", 4);
    s.mesh.elements_between_crossovers = m.value("elements_between_crossovers", 8);
  }
  check_weave(s, file);
  return s;
}

WeaveSpec load_weave(const std::string& path) {
  const auto doc = common::load_validated(path, common::schema_dir() + "/weave.schema.json");
  return weave_from_json(doc, path);
}

void check_weave(const WeaveSpec& s, const std::string& file) {
  const int nw = s.n_warp(), nf = s.n_weft();
  if (nw < 2 || nf < 2)
    throw common::InputError(file, "/pattern", std::to_string(nw) + " x " + std::to_string(nf),
                             "at least 2 warp x 2 weft yarns");
  for (int i = 0; i < nw; ++i) {
    int over = 0;
    for (int j = 0; j < nf; ++j) over += s.pattern[i][j] ? 1 : 0;
    if (over == 0 || over == nf)
      throw common::InputError(file, "/pattern/" + std::to_string(i),
                               "warp yarn " + std::to_string(i) + " " +
                                   (over == 0 ? "under" : "over") + " all " + std::to_string(nf) +
                                   " weft yarns (never interlaces)",
                               "at least one 1 and one 0 per row");
  }
  for (int j = 0; j < nf; ++j) {
    int over = 0;
    for (int i = 0; i < nw; ++i) over += s.pattern[i][j] ? 1 : 0;
    if (over == 0 || over == nw)
      throw common::InputError(file, "/pattern (column " + std::to_string(j) + ")",
                               "weft yarn " + std::to_string(j) + " " +
                                   (over == 0 ? "over" : "under") + " all " + std::to_string(nw) +
                                   " warp yarns (never interlaces)",
                               "at least one 1 and one 0 per column");
  }
  const auto family = [&](const YarnFamilySpec& f, const std::string& name) {
    if (!(f.width_mm < f.spacing_mm))
      throw common::InputError(file, "/" + name + "/width_mm",
                               num(f.width_mm) + " mm with spacing_mm " + num(f.spacing_mm) + " mm",
                               "a width smaller than the spacing (neighbouring " + name +
                                   " yarns would overlap)");
    if (!(f.thickness_mm < f.width_mm))
      throw common::InputError(file, "/" + name + "/thickness_mm",
                               num(f.thickness_mm) + " mm with width_mm " + num(f.width_mm) + " mm",
                               "a thickness smaller than the width (flat yarn sections)");
  };
  family(s.warp, "warp");
  family(s.weft, "weft");
  const auto& m = s.mesh;
  if (m.elements_thickness < 4 || m.elements_thickness % 2)
    throw common::InputError(file, "/mesh/elements_thickness", std::to_string(m.elements_thickness),
                             "an even number >= 4");
  const int ring = m.elements_thickness / 4;
  if (m.elements_width % 2 || m.elements_width < 2 * ring + 2)
    throw common::InputError(file, "/mesh/elements_width", std::to_string(m.elements_width),
                             "an even number >= " + std::to_string(2 * ring + 2));
  if (m.elements_between_crossovers < 2 || m.elements_between_crossovers % 2)
    throw common::InputError(file, "/mesh/elements_between_crossovers",
                             std::to_string(m.elements_between_crossovers), "an even number >= 2");
}

WeaveSpec with_density(WeaveSpec s, const std::string& preset) {
  auto& m = s.mesh;
  if (preset == "coarse") {
    m.elements_width = round_even(0.75 * m.elements_width, 4);
    m.elements_thickness = 4;
    m.elements_between_crossovers = round_even(0.5 * m.elements_between_crossovers, 2);
  } else if (preset == "fine") {
    m.elements_width = round_even(1.5 * m.elements_width, 4);
    m.elements_thickness = m.elements_thickness + 2;
    m.elements_between_crossovers = round_even(1.5 * m.elements_between_crossovers, 2);
  } else if (preset != "default") {
    throw common::InputError("--density", "", "\"" + preset + "\"", "coarse, default or fine");
  }
  check_weave(s, "--density " + preset);
  return s;
}

}  // namespace wovenform::meso
