#include "pipelines/compare/simulated_tests.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/errors.hpp"
#include "macro/scenes/scene.hpp"
#include "pipelines/compare/comparison.hpp"
#include "pipelines/compare/dataset.hpp"
#include "pipelines/compare/svg_plot.hpp"
#include "pipelines/form_output.hpp"

namespace wovenform::pipelines::compare {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {
constexpr double deg = 180.0 / std::numbers::pi;

/// Bias-extension zone of a reference point (ideal kinematics, yarns at +-45 deg): A if both
/// yarns through it end on the same clamp, B if one yarn ends on a clamp, C if neither does.
char be_zone(double x, double y, double W, double H) {
  const double a = x - y, b = x + y;
  const bool plus_bottom = a >= 0 && a <= W, minus_bottom = b >= 0 && b <= W;
  const bool plus_top = a >= -H && a <= W - H, minus_top = b >= H && b <= W + H;
  const int hits = (plus_bottom || plus_top) + (minus_bottom || minus_top);
  if ((plus_bottom && minus_bottom) || (plus_top && minus_top)) return 'A';
  return hits == 0 ? 'C' : 'B';
}

std::string pct(double v) { return fmt(100 * v, 3) + " %"; }

Dataset only_size(Dataset d, double W, double H) {
  std::vector<Curve> keep;
  for (const auto& c : d.curves)
    if (std::abs(c.width_mm - W) < 0.5 && std::abs(c.length_mm - H) < 0.5) keep.push_back(c);
  if (keep.empty()) throw common::InputError(d.file + ": no curve of a " + fmt(W) + " x " + fmt(H) + " mm specimen");
  d.curves = keep;
  d.title += " (" + fmt(W) + " x " + fmt(H) + " mm specimens only)";
  return d;
}

json run_json(const SimRun& r) {
  const auto& s = r.summary;
  return {{"kind", r.kind},
          {"dir", r.dir},
          {"element_size_mm", r.element_mm},
          {"duration_s", r.duration_s},
          {"time_step_factor", r.time_step_factor},
          {"elements", s.value("elements", 0)},
          {"steps", s.value("steps", 0)},
          {"time_step_s", s.value("time_step_s", 0.0)},
          {"wall_time_s", s.value("wall_time_s", 0.0)},
          {"kinetic_to_internal_max", s.value("kinetic_to_internal_max", 0.0)},
          {"energy_balance_rel_error", s.value("energy_balance_rel_error", 0.0)}};
}
}  // namespace

double bias_extension_ideal_gamma(double d_mm, double width_mm, double length_mm) {
  const double D = length_mm - width_mm;
  return 0.5 * std::numbers::pi - 2 * std::acos(std::min(1.0, (D + d_mm) / (std::numbers::sqrt2 * D)));
}

NormalizedCurve bias_extension_normalize(const std::vector<double>& d_mm, const std::vector<double>& force_N,
                                         double width_mm, double length_mm, double step_deg) {
  if (d_mm.size() != force_N.size() || d_mm.size() < 2)
    throw common::InputError("bias_extension_normalize: need >= 2 (displacement, force) pairs of equal count");
  const double W = width_mm, H = length_mm;
  std::vector<double> g_deg, f;
  for (std::size_t i = 0; i < d_mm.size(); ++i) {
    const double g = bias_extension_ideal_gamma(d_mm[i], W, H) * deg;
    if (!g_deg.empty() && g <= g_deg.back()) continue;  // keep gamma increasing
    g_deg.push_back(g);
    f.push_back(force_N[i]);
  }
  NormalizedCurve out;
  if (g_deg.size() < 2) return out;
  const double g_end = g_deg.back();
  for (int k = 1; k * step_deg <= g_end + 1e-12; ++k) {
    const double gd = k * step_deg;
    if (gd < g_deg.front()) continue;
    double F = 0;
    if (!interpolate(g_deg, f, gd, 1e300, F)) continue;
    const double g = gd / deg;
    const double a = (H / W - 1) * F * (std::cos(0.5 * g) - std::sin(0.5 * g));
    const double b = (2 * H - 3 * W) * std::cos(g);
    double fsh;
    // F_sh(gamma/2) from the part already solved; before it, F_sh linear from 0 (implicit)
    double half = 0;
    if (!out.gamma_deg.empty() && 0.5 * gd >= out.gamma_deg.front() &&
        interpolate(out.gamma_deg, out.fnorm_N_per_mm, 0.5 * gd, 1e300, half)) {
      fsh = (a - W * half * std::cos(0.5 * g)) / b;
    } else if (!out.gamma_deg.empty()) {
      // between 0 and the first solved point: linear from the origin
      half = out.fnorm_N_per_mm.front() * 0.5 * gd / out.gamma_deg.front();
      fsh = (a - W * half * std::cos(0.5 * g)) / b;
    } else {
      fsh = a / (b + 0.5 * W * std::cos(0.5 * g));
    }
    out.gamma_deg.push_back(gd);
    out.fnorm_N_per_mm.push_back(fsh);
  }
  return out;
}

SimRun run_simulated(const std::string& kind, const std::string& tables_path, const std::string& dir,
                     double element_mm, double duration_s, double time_step_factor, bool quiet) {
  json doc = common::parse_json_file(common::data_dir() + "/scenes/" + kind + ".json");
  doc["material"]["tables"] = fs::absolute(tables_path).string();
  doc["mesh"]["element_size_mm"] = element_mm;
  if (duration_s > 0) doc["solver"]["duration_s"] = duration_s;
  if (time_step_factor > 0) doc["solver"]["time_step_factor"] = time_step_factor;
  doc["solver"]["threads"] = 1;
  doc["output"]["xdmf"] = false;
  doc["output"]["png"] = false;
  doc["description"] = doc.value("description", std::string()) + " [wovenform compare: element " + fmt(element_mm) +
                       " mm" + (duration_s > 0 ? ", duration " + fmt(duration_s) + " s" : "") +
                       (time_step_factor > 0 ? ", time-step factor " + fmt(time_step_factor) : "") + "]";
  fs::create_directories(dir);
  const std::string scene = dir + "/scene.json";
  common::write_text_atomic(scene, doc.dump(2) + "\n");
  SimRun r;
  r.kind = kind;
  r.dir = dir;
  r.element_mm = element_mm;
  r.summary = run_form(scene, dir, 1, true);
  r.duration_s = r.summary["input"]["solver"].value("duration_s", duration_s);
  r.time_step_factor = r.summary["input"]["solver"].value("time_step_factor", time_step_factor);
  if (!quiet)
    std::printf("compare: %s %s mm: %d elements, %d steps, %.3g s\n", kind.c_str(), fmt(element_mm).c_str(),
                r.summary.value("elements", 0), r.summary.value("steps", 0), r.summary.value("wall_time_s", 0.0));
  return r;
}

NormalizedCurve picture_frame_curve(const SimRun& r) {
  NormalizedCurve c;
  const auto& pf = r.summary.at("picture_frame");
  const auto g = pf.at("shear_angle_deg").get<std::vector<double>>();
  const auto f = pf.at("normalized_shear_force_N_per_mm").get<std::vector<double>>();
  for (std::size_t i = 0; i < g.size(); ++i)
    if (c.gamma_deg.empty() || g[i] > c.gamma_deg.back()) {
      c.gamma_deg.push_back(g[i]);
      c.fnorm_N_per_mm.push_back(f[i]);
    }
  return c;
}

void bias_extension_force(const SimRun& r, std::vector<double>& d_mm, std::vector<double>& force_N) {
  const std::string file = r.dir + "/history.csv";
  const auto t = common::read_csv(file);
  d_mm = common::column_as_double(t, "top_clamp_displacement_mm", file);
  force_N = common::column_as_double(t, "top_clamp_force_N", file);
}

double bias_extension_zone_c_mean_deg(const SimRun& r, double margin_mm, int* n_elements) {
  const auto scene = macro::load_scene(r.dir + "/scene.json");
  const auto& m = scene.model.mesh;
  const double W = scene.specimen_width_mm, H = scene.specimen_length_mm;
  const std::string file = r.dir + "/elements.csv";
  const auto t = common::read_csv(file);
  const auto g = common::column_as_double(t, "shear_angle_deg", file);
  if (g.size() != m.elements())
    throw common::InputError(file + ": " + std::to_string(g.size()) + " rows, expected " + std::to_string(m.elements()));
  double sum = 0;
  int n = 0;
  auto visit = [&](const auto& nodes, std::size_t e) {
    macro::Vec3 c{0, 0, 0};
    for (int k : nodes) c = c + (1.0 / static_cast<double>(nodes.size())) * m.x0[static_cast<std::size_t>(k)];
    for (double dx : {-margin_mm, 0.0, margin_mm})
      for (double dy : {-margin_mm, 0.0, margin_mm})
        if (be_zone(c.x + dx, c.y + dy, W, H) != 'C') return;
    sum += g[e];
    ++n;
  };
  for (std::size_t e = 0; e < m.quads.size(); ++e) visit(m.quads[e], e);
  for (std::size_t e = 0; e < m.tris.size(); ++e) visit(m.tris[e], m.quads.size() + e);
  if (n_elements) *n_elements = n;
  if (n == 0) throw common::NumericalError(file + ": no element inside zone C (mesh too coarse)");
  return sum / n;
}

double picture_frame_max_rel_error(const NormalizedCurve& c, const common::MaterialTables& t, double lo_deg,
                                   double hi_deg) {
  const double p = t.warp_spacing_mm * t.weft_spacing_mm;
  double worst = 0;
  int n = 0;
  for (std::size_t i = 0; i < c.gamma_deg.size(); ++i) {
    const double gd = c.gamma_deg[i];
    if (gd < lo_deg || gd > hi_deg) continue;
    const double g = gd / deg, exact = t.c_Nmm(g) / (p * std::cos(g));
    worst = std::max(worst, std::abs(c.fnorm_N_per_mm[i] - exact) / std::abs(exact));
    ++n;
  }
  if (n == 0) throw common::NumericalError("picture frame: no simulated point between " + fmt(lo_deg) + " and " + fmt(hi_deg) + " deg");
  return worst;
}

ExtraOutputs simulated_tests(const std::string& tables_path, const common::MaterialTables& t,
                             const std::string& out_dir, bool quiet) {
  ExtraOutputs out;
  // picture frame
  const SimRun pf = run_simulated("picture_frame", tables_path, out_dir + "/sim_picture_frame", 14, 1.0, 0, quiet);
  const auto pfc = picture_frame_curve(pf);
  const Dataset dpf = load_dataset("cao2008/pf_plain_normalized");
  const auto cpf = compare_curve(pfc.gamma_deg, pfc.fnorm_N_per_mm, dpf, "simulated picture frame (macro, 14 mm)");
  const double pf_self = picture_frame_max_rel_error(pfc, t, 5, 55);
  auto spf = comparison_section(cpf, dpf, "Simulated picture frame against " + dpf.name);
  spf.html = "<p>Macro picture frame, 140 mm frame, " + std::to_string(pf.summary.value("elements", 0)) +
             " elements of 14 mm, " + fmt(pf.duration_s) + " s; kinetic/internal at most " +
             pct(pf.summary.value("kinetic_to_internal_max", 0.0)) +
             ". F_norm from the crosshead force through C_s = F L sin(phi/2)/S, F_norm = C_s/cos(gamma). "
             "Largest departure from the input C(gamma) over 5-55 deg: " + pct(pf_self) + ".</p>" + spf.html;
  out.sections.push_back(spf);
  json jpf = comparison_json(cpf, dpf);
  jpf["run"] = run_json(pf);
  jpf["max_rel_error_vs_input_5_55_deg"] = pf_self;
  out.json["simulated_picture_frame"] = jpf;

  // bias extension
  const SimRun be = run_simulated("bias_extension", tables_path, out_dir + "/sim_bias_extension", 7, 0.3, 0, quiet);
  std::vector<double> d, F;
  bias_extension_force(be, d, F);
  const double W = be.summary["input"]["process"]["width_mm"], H = be.summary["input"]["process"]["length_mm"];
  const auto bec = bias_extension_normalize(d, F, W, H);
  const Dataset dben = load_dataset("cao2008/be_plain_normalized");
  const auto cben = compare_curve(bec.gamma_deg, bec.fnorm_N_per_mm, dben, "simulated bias extension, Eq. 18");
  const std::string run_text = "<p>Macro bias extension, " + fmt(W) + " x " + fmt(H) + " mm at +-45 deg, " +
                               std::to_string(be.summary.value("elements", 0)) + " elements of 7 mm, " +
                               fmt(be.duration_s) + " s; kinetic/internal at most " +
                               pct(be.summary.value("kinetic_to_internal_max", 0.0)) + ".";
  auto sben = comparison_section(cben, dben, "Simulated bias extension (Eq. 18) against " + dben.name);
  sben.html = run_text + " The top-clamp force is normalized with Eq. 18 of the Cao README (from small angles "
              "upward, gamma from the ideal kinematics, Eq. 13). The README's caveat 1 applies: the published "
              "normalized curves are 2-5 times above what Eq. 18 gives from the published forces.</p>" + sben.html;
  out.sections.push_back(sben);
  json jben = comparison_json(cben, dben);
  jben["run"] = run_json(be);
  out.json["simulated_bias_extension_normalized"] = jben;

  const Dataset dbef = only_size(load_dataset("cao2008/be_plain_force_displacement"), W, H);
  ModelCurve mc{"simulated bias extension force", {}, {}};
  for (std::size_t i = 0; i < d.size(); ++i)
    if (mc.x.empty() || d[i] > mc.x.back()) {
      mc.x.push_back(d[i]);
      mc.y.push_back(F[i]);
    }
  const auto cbef = compare_dataset(dbef, [&](const Curve&) { return mc; }, true);
  auto sbef = comparison_section(cbef, dbef, "Simulated bias extension force against " + dbef.name);
  sbef.html = run_text + "</p>" + sbef.html;
  out.sections.push_back(sbef);
  json jbef = comparison_json(cbef, dbef);
  jbef["run"] = run_json(be);
  out.json["simulated_bias_extension_force"] = jbef;

  // zone C against the ideal kinematics
  int nc = 0;
  const double gc = bias_extension_zone_c_mean_deg(be, 0.5 * 7, &nc);
  const double dfin = be.summary["final_drives"]["top_clamp"]["displacement_mm"];
  const double gi = bias_extension_ideal_gamma(dfin, W, H) * deg;
  const double bmax = be.summary.value("max_shear_angle_deg", 0.0);
  out.json["bias_extension_zone_c"] = {{"displacement_mm", dfin},
                                       {"ideal_shear_angle_deg", gi},
                                       {"zone_c_mean_shear_angle_deg", gc},
                                       {"zone_c_elements", nc},
                                       {"departure_deg", gc - gi},
                                       {"departure_rel", (gc - gi) / gi},
                                       {"max_shear_angle_deg", bmax}};
  out.sections.push_back(
      {"Simulated bias extension: central shear angle against the ideal kinematics",
       "<p>Zone C (elements whose reference centroid lies at least 3.5 mm inside the ideal central zone) at the "
       "final crosshead displacement, from elements.csv of the run above.</p>" +
           html_table({"displacement [mm]", "ideal gamma (Eq. 13) [deg]", "zone C mean [deg]", "elements",
                       "departure [deg]", "departure [%]", "largest |gamma| [deg]"},
                      {{fmt(dfin), fmt(gi), fmt(gc), std::to_string(nc), fmt(gc - gi, 3), fmt(100 * (gc - gi) / gi, 3),
                        fmt(bmax)}})});
  return out;
}

ExtraOutputs speed_study(const std::string& tables_path, const common::MaterialTables& t,
                         const std::string& out_dir, bool quiet) {
  struct Row {
    SimRun run;
    std::string error_text;
    double error = 0;  // relative [-]
  };
  std::vector<Row> pf, be, sb;
  const std::string base = out_dir + "/speed";
  for (double h : {28.0, 20.0, 14.0})
    pf.push_back({run_simulated("picture_frame", tables_path, base + "/pf_" + fmt(h), h, 1.0, 0, quiet), "", 0});
  pf.push_back({run_simulated("picture_frame", tables_path, base + "/pf_20_tsf0.5", 20, 1.0, 0.5, quiet), "", 0});
  for (auto& r : pf) {
    r.error = picture_frame_max_rel_error(picture_frame_curve(r.run), t, 5, 55);
    r.error_text = "max |F_norm - exact| / exact over 5-55 deg: " + pct(r.error);
  }
  for (double h : {10.0, 7.0, 5.0})
    be.push_back({run_simulated("bias_extension", tables_path, base + "/be_" + fmt(h), h, 0.3, 0, quiet), "", 0});
  std::vector<double> gcs;
  for (auto& r : be) gcs.push_back(bias_extension_zone_c_mean_deg(r.run, 0.5 * r.run.element_mm));
  for (std::size_t i = 0; i < be.size(); ++i) {
    be[i].error = std::abs(gcs[i] - gcs.back()) / std::abs(gcs.back());
    be[i].error_text = "zone C mean " + fmt(gcs[i]) + " deg; |diff| to 5 mm run " + pct(be[i].error);
  }
  for (double h : {6.0, 5.0, 4.0})
    sb.push_back({run_simulated("square_box", tables_path, base + "/sb_" + fmt(h), h, 0, 0, quiet), "", 0});
  const double mx_f = sb.back().run.summary["max_shear_angle_deg"], mn_f = sb.back().run.summary["mean_abs_shear_angle_deg"];
  for (auto& r : sb) {
    const double mx = r.run.summary["max_shear_angle_deg"], mn = r.run.summary["mean_abs_shear_angle_deg"];
    const double e_max = std::abs(mx - mx_f) / mx_f, e_mean = std::abs(mn - mn_f) / mn_f;
    r.error = std::max(e_max, e_mean);
    r.error_text = "max " + fmt(mx) + " deg (" + pct(e_max) + "), mean |gamma| " + fmt(mn) + " deg (" + pct(e_mean) +
                   ") vs 4 mm run";
  }
  ExtraOutputs out;
  std::vector<std::vector<std::string>> rows;
  json jr = json::array();
  SvgPlot plot;
  plot.title = "Speed against error (one thread)";
  plot.x_label = "wall time [s]";
  plot.y_label = "relative error [-]";
  plot.log_x = plot.log_y = true;
  int colour = 0;
  for (auto* group : {&pf, &be, &sb}) {
    SvgSeries s;
    s.label = group->front().run.kind;
    s.color = palette(colour++);
    s.markers = true;
    for (const auto& r : *group) {
      const auto& su = r.run.summary;
      rows.push_back({r.run.kind, fmt(r.run.element_mm), std::to_string(su.value("elements", 0)),
                      std::to_string(su.value("steps", 0)), fmt(su.value("time_step_s", 0.0), 3),
                      fmt(r.run.time_step_factor, 2), fmt(su.value("wall_time_s", 0.0), 3),
                      pct(su.value("kinetic_to_internal_max", 0.0)), r.error_text});
      json j = run_json(r.run);
      j["error_rel"] = r.error;
      j["error"] = r.error_text;
      jr.push_back(j);
      // the finest run is the reference of its own group (error 0): not plotted on a log axis
      if (r.error > 0) {
        s.x.push_back(su.value("wall_time_s", 0.0));
        s.y.push_back(r.error);
      }
    }
    plot.series.push_back(s);
  }
  out.json["speed_study"] = {{"threads", 1}, {"runs", jr}};
  out.sections.push_back(
      {"Speed against error",
       "<p>One thread, one run after another, on whatever else the machine was doing (wall times are "
       "measured, not exclusive). Picture frame: against the exact answer (the input C(gamma)). Bias extension "
       "and square box: against the finest run of the group (which therefore has error 0 and is not plotted). "
       "The picture frame at 20 mm is run at the default time-step factor and at 0.5.</p>" +
           html_table({"case", "element [mm]", "elements", "steps", "time step [s]", "time-step factor",
                       "wall time [s]", "kinetic/internal max", "error"},
                      rows) +
           plot.render()});
  return out;
}

}  // namespace wovenform::pipelines::compare
