#include "pipelines/drape_output.hpp"
#include "pipelines/compare/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "common/png_image.hpp"
#include "common/stopwatch.hpp"
#include "common/table1d.hpp"
#include "common/xdmf_writer.hpp"
#include "pipelines/field_picture.hpp"
#include "pipelines/xdmf_tools.hpp"

namespace wovenform::pipelines {

namespace fs = std::filesystem;
using json = nlohmann::json;
using common::InputError;
using common::to_string_g;
using macro::Vec3;
constexpr double deg = 180.0 / std::numbers::pi;

double locking_angle_from_shear(const macro::WovenMaterial& m, double factor) {
  const double d = 0.05 / deg;
  auto slope = [&](double g) { return (m.shear_couple(g + d) - m.shear_couple(g - d)) / (2 * d); };
  double smin = std::numeric_limits<double>::infinity(), gmin = 0;
  for (double g = 0.5 / deg; g <= 40 / deg; g += 0.25 / deg)
    if (const double s = slope(g); s < smin) {
      smin = s;
      gmin = g;
    }
  if (!(smin > 0)) return 0;
  for (double g = gmin; g <= 80 / deg; g += 0.25 / deg)
    if (slope(g) >= factor * smin) return g;
  return 0;
}

SceneDrape drape_scene(const macro::Scene& scene) {
  const json& dj = scene.input.contains("drape") ? scene.input["drape"] : json::object();
  const std::string& file = scene.file;
  SceneDrape r;
  r.tool = dj.value("tool", std::string("punch"));
  const macro::Tool* tool = nullptr;
  std::string names;
  for (const auto& t : scene.model.tools) {
    names += (names.empty() ? "" : ", ") + t.name;
    if (t.name == r.tool) tool = &t;
  }
  if (!tool)
    throw InputError(
        file, "/drape/tool", "\"" + r.tool + "\"",
        "the name of a tool of the scene (" + (names.empty() ? std::string("none") : names) + ")");
  // the tool at the end of its stroke: that is where the formed fabric lies on it
  const Vec3 a = tool->motion.axis;
  const bool driven = tool->motion.kind == macro::ToolMotion::Kind::displacement;
  const Vec3 shift = driven ? tool->motion.amplitude * a : Vec3{0, 0, 0};
  macro::DrapeSurface surf{
      [tool, shift](Vec3 x) { return macro::tool_closest(*tool, shift, x); },
      dj.contains("offset_mm") ? dj["offset_mm"].get<double>() : 0.5 * scene.model.thickness_mm};
  r.offset_mm = surf.offset_mm;
  const auto& mesh = scene.model.mesh;
  r.cell_mm = dj.contains("cell_mm") ? dj["cell_mm"].get<double>() : mesh.element_size_mm;
  r.depth_mm = dj.contains("depth_mm") ? dj["depth_mm"].get<double>()
               : driven                ? tool->motion.amplitude
                                       : std::numeric_limits<double>::infinity();
  // blank outline (reference) and centre
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, zc = 0;
  for (const Vec3& p : mesh.x0) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
    zc += p.z / static_cast<double>(mesh.x0.size());
  }
  const Vec3 c{0.5 * (x0 + x1), 0.5 * (y0 + y1), zc};
  const double diag = std::hypot(x1 - x0, y1 - y0);
  macro::FishnetSpec spec;
  // the fabric meets the mould from ahead of its motion (a punch); a fixed mould may be met from
  // behind
  Vec3 up = a;
  if (dj.contains("start_mm")) {
    spec.start = {dj["start_mm"][0].get<double>(), dj["start_mm"][1].get<double>(),
                  dj["start_mm"][2].get<double>()};
  } else {
    const double reach = 2 * diag + norm(shift) + 10;
    try {
      spec.start = macro::ray_to_surface(surf, c, a, reach, 0.25 * r.cell_mm);
    } catch (const common::NumericalError&) {
      try {
        up = -1.0 * a;
        spec.start = macro::ray_to_surface(surf, c, up, reach, 0.25 * r.cell_mm);
      } catch (const common::NumericalError& e) {
        throw InputError(file + ": at /drape: " + e.what() +
                         " (give /drape/start_mm or another /drape/tool)");
      }
    }
  }
  spec.warp_dir = mesh.warp_dir;
  spec.weft_dir = mesh.weft_dir;
  spec.cell_mm = r.cell_mm;
  const int n = static_cast<int>(std::ceil(0.5 * diag / r.cell_mm)) + 1;
  spec.i_min = spec.j_min = -n;
  spec.i_max = spec.j_max = n;
  const double tol = 1e-9 * diag, depth = r.depth_mm;
  const Vec3 w0 = mesh.warp_dir, f0 = mesh.weft_dir;
  Vec3 start_on = spec.start;
  auto ref = [=](int i, int j) { return c + (r.cell_mm * i) * w0 + (r.cell_mm * j) * f0; };
  spec.keep = [&, ref](int i, int j, Vec3 p) {
    const Vec3 X = ref(i, j);
    if (X.x < x0 - tol || X.x > x1 + tol || X.y < y0 - tol || X.y > y1 + tol)
      return false;                         // beyond the blank
    return dot(start_on - p, up) <= depth;  // beyond the mould region
  };
  try {
    try {
      start_on = macro::project_to_surface(surf, spec.start);
    } catch (const common::NumericalError& e) {
      throw InputError(e.what());
    }
    const auto t0 = common::Clock::now();
    if (dj.value("directions", std::string("blank")) == "shear_minimising") {
      r.rotation_rad = macro::shear_minimising_rotation(surf, spec);
      const Vec3 nrm = surf.at(start_on).normal;
      const double cs = std::cos(r.rotation_rad), sn = std::sin(r.rotation_rad);
      spec.warp_dir = cs * w0 + sn * cross(nrm, w0);
      spec.weft_dir = cs * f0 + sn * cross(nrm, f0);
    }
    r.net = macro::drape_fishnet(surf, spec);
    r.drape_time_s = common::seconds_since(t0);
  } catch (const InputError& e) {
    throw InputError(file + ": at /drape: " + e.what());
  }
  for (const auto& ij : r.net.node_ij) r.x_ref.push_back(ref(ij[0], ij[1]));
  if (r.net.quads.empty())
    throw InputError(file, "/drape", "a net without a single cell",
                     "a mould region larger than one cell (check /drape/depth_mm, cell_mm, tool)");
  return r;
}

namespace {
Vec3 centroid(const std::vector<Vec3>& x, const std::array<int, 4>& q) {
  return 0.25 * (x[static_cast<std::size_t>(q[0])] + x[static_cast<std::size_t>(q[1])] +
                 x[static_cast<std::size_t>(q[2])] + x[static_cast<std::size_t>(q[3])]);
}

/// Panels of cell values on the flat reference lattice, side by side, each with its colour bar.
struct Panel {
  std::string title, bar;
  const std::vector<double>* v;
  double vmin, vmax;
};
void write_panels_png(const std::string& path, const std::string& title,
                      const std::vector<Vec3>& x_ref, const std::vector<std::array<int, 4>>& quads,
                      const std::vector<Panel>& panels) {
  const int pw = 520, ph = 520, bar = 130, top = 70,
            W = static_cast<int>(panels.size()) * (pw + bar) + 20, H = ph + top + 40;
  common::Image img(W, H);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& q : quads)
    for (int k : q) {
      xmin = std::min(xmin, x_ref[static_cast<std::size_t>(k)].x);
      xmax = std::max(xmax, x_ref[static_cast<std::size_t>(k)].x);
      ymin = std::min(ymin, x_ref[static_cast<std::size_t>(k)].y);
      ymax = std::max(ymax, x_ref[static_cast<std::size_t>(k)].y);
    }
  const double s =
      std::min((pw - 20) / std::max(xmax - xmin, 1e-9), (ph - 40) / std::max(ymax - ymin, 1e-9));
  img.text(10, 10, title, {0, 0, 0}, 2);
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const int ox = 10 + static_cast<int>(p) * (pw + bar), oy = top;
    img.text(ox, oy - 24, panels[p].title, {0, 0, 0}, 2);
    const double lo = panels[p].vmin, hi = panels[p].vmax > lo ? panels[p].vmax : lo + 1;
    for (std::size_t e = 0; e < quads.size(); ++e) {
      const double val = (*panels[p].v)[e];
      const common::Rgb col =
          common::colormap(std::isnan(val) ? val : std::clamp((val - lo) / (hi - lo), 0.0, 1.0));
      double sx[4], sy[4];
      for (int k = 0; k < 4; ++k) {
        const Vec3 X = x_ref[static_cast<std::size_t>(quads[e][k])];
        sx[k] = ox + 10 + s * (X.x - xmin);
        sy[k] = oy + 10 + s * (ymax - X.y);
      }
      const double z[3] = {0, 0, 0};
      const common::Rgb cs[3] = {col, col, col};
      const double ax[3] = {sx[0], sx[1], sx[2]}, ay[3] = {sy[0], sy[1], sy[2]};
      const double bx[3] = {sx[0], sx[2], sx[3]}, by[3] = {sy[0], sy[2], sy[3]};
      img.triangle(ax, ay, z, cs);
      img.triangle(bx, by, z, cs);
    }
    common::colorbar(img, ox + pw, oy + 10, bar - 10, ph - 60, lo, hi, panels[p].bar);
  }
  img.text(10, H - 28,
           "flat reference lattice of the net (x right, y up). grey: no form element within the "
           "match distance",
           {0, 0, 0}, 2);
  img.write_png(path);
}
}  // namespace

DrapeFormComparison compare_with_form(const SceneDrape& d, const std::string& form_dir,
                                      const macro::FabricMesh* mesh) {
  const std::string path = form_dir + "/elements.csv";
  const common::CsvTable t = common::read_csv(path);
  const auto fx = common::column_as_double(t, "x_mm", path),
             fy = common::column_as_double(t, "y_mm", path),
             fz = common::column_as_double(t, "z_mm", path),
             fg = common::column_as_double(t, "shear_angle_deg", path);
  if (fx.empty()) throw InputError(path + ": no elements");
  double h_form = 0;
  // The form run's element size, if its summary says it (an unreadable one only loses that),
  // read like every JSON input: a hostile summary.json must not reach the parser unchecked.
  if (fs::exists(form_dir + "/summary.json")) {
    try {
      const json s = common::parse_json_file(form_dir + "/summary.json");
      const auto h = s.find("element_size_mm");
      if (h != s.end() && h->is_number()) h_form = h->get<double>();
    } catch (const InputError&) {
    }
  }
  DrapeFormComparison c;
  c.match_mm = std::max(d.cell_mm, h_form > 0 ? h_form : d.cell_mm);
  const bool by_ref = mesh && mesh->elements() == fx.size();
  c.matched_by = by_ref ? "reference position" : "final position";
  std::vector<Vec3> key_pos(fx.size());
  for (std::size_t k = 0; k < fx.size(); ++k) {
    if (!by_ref) {
      key_pos[k] = {fx[k], fy[k], fz[k]};
    } else if (k < mesh->quads.size()) {
      key_pos[k] = centroid(mesh->x0, mesh->quads[k]);
    } else {
      const auto& tr = mesh->tris[k - mesh->quads.size()];
      key_pos[k] = (1.0 / 3) * (mesh->x0[static_cast<std::size_t>(tr[0])] +
                                mesh->x0[static_cast<std::size_t>(tr[1])] +
                                mesh->x0[static_cast<std::size_t>(tr[2])]);
    }
  }
  // uniform bucket grid of the form centroids, bucket = match distance
  const double b = c.match_mm;
  auto key = [b](double x, double y, double z) {
    const auto q = [b](double v) { return static_cast<long long>(std::floor(v / b)) & 0x1fffff; };
    return (q(x) << 42) | (q(y) << 21) | q(z);
  };
  std::unordered_map<long long, std::vector<std::size_t>> grid;
  for (std::size_t k = 0; k < fx.size(); ++k)
    grid[key(key_pos[k].x, key_pos[k].y, key_pos[k].z)].push_back(k);
  double s2 = 0, sum = 0, gap = 0;
  for (std::size_t e = 0; e < d.net.quads.size(); ++e) {
    const Vec3 pf = centroid(d.net.x, d.net.quads[e]);
    const Vec3 p = by_ref ? centroid(d.x_ref, d.net.quads[e]) : pf;
    double best = c.match_mm * c.match_mm;
    std::size_t found = fx.size();
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const auto it = grid.find(key(p.x + i * b, p.y + j * b, p.z + k * b));
          if (it == grid.end()) continue;
          for (std::size_t m : it->second) {
            const Vec3 q = key_pos[m] - p;
            if (const double dd = dot(q, q); dd <= best) {
              best = dd;
              found = m;
            }
          }
        }
    const double gd = d.net.gamma_rad[e] * deg;
    c.drape_deg.push_back(gd);
    c.form_deg.push_back(found < fx.size() ? fg[found] : std::numeric_limits<double>::quiet_NaN());
    if (found == fx.size()) continue;
    ++c.matched;
    const double diff = fg[found] - gd, g = norm(Vec3{fx[found], fy[found], fz[found]} - pf);
    s2 += diff * diff;
    sum += diff;
    gap += g;
    c.max_gap_mm = std::max(c.max_gap_mm, g);
    c.max_abs_diff_deg = std::max(c.max_abs_diff_deg, std::abs(diff));
    c.max_abs_drape_deg = std::max(c.max_abs_drape_deg, std::abs(gd));
    c.max_abs_form_deg = std::max(c.max_abs_form_deg, std::abs(fg[found]));
  }
  if (c.matched > 0) {
    c.rms_diff_deg = std::sqrt(s2 / static_cast<double>(c.matched));
    c.mean_diff_deg = sum / static_cast<double>(c.matched);
    c.mean_gap_mm = gap / static_cast<double>(c.matched);
  }
  return c;
}

json run_drape(const std::string& scene_path, const std::string& out_dir,
               const std::string& compare_form_dir, bool quiet) {
  const auto t0 = common::Clock::now();
  const macro::Scene scene = macro::load_scene(scene_path);
  if (!compare_form_dir.empty() && !fs::exists(compare_form_dir + "/elements.csv"))
    throw InputError("--compare-form: " + compare_form_dir +
                     "/elements.csv not found (expected the output directory of `wovenform form`)");
  const SceneDrape d = drape_scene(scene);
  const auto& net = d.net;
  const json& dj = scene.input.contains("drape") ? scene.input["drape"] : json::object();
  double lock = dj.contains("locking_angle_deg") ? dj["locking_angle_deg"].get<double>() / deg
                                                 : locking_angle_from_shear(scene.model.material);
  const std::string lock_source = dj.contains("locking_angle_deg")
                                      ? "input /drape/locking_angle_deg"
                                  : lock > 0 ? "shear curve: first angle where dC/dgamma reaches "
                                               "10 times its smallest value (0-40 deg)"
                                             : "none found in the shear curve up to 80 deg";
  const common::DirectoryLock dir_lock(out_dir);  // one run per directory (a second one exits 2)
  for (const char* f :
       {"summary.json", "elements.csv", "result.xdmf", "result.h5", "shear_angle.png",
        "locking_exceedance.png", "drape_vs_form.json", "drape_vs_form.png", "report.html"})
    fs::remove(fs::path(out_dir) / f);
  const std::size_t nc = net.quads.size();
  std::vector<double> gdeg(nc), over(nc), e11(nc), e22(nc);
  double area = 0, over_area = 0, max_g = 0, mean_g = 0, max_e = 0;
  for (std::size_t e = 0; e < nc; ++e) {
    const auto& q = net.quads[e];
    auto X = [&](int k) { return net.x[static_cast<std::size_t>(q[static_cast<std::size_t>(k)])]; };
    gdeg[e] = net.gamma_rad[e] * deg;
    over[e] = lock > 0 ? std::max(0.0, std::abs(gdeg[e]) - lock * deg) : 0.0;
    e11[e] = std::log(0.5 * (norm(X(1) - X(0)) + norm(X(2) - X(3))) / d.cell_mm);
    e22[e] = std::log(0.5 * (norm(X(3) - X(0)) + norm(X(2) - X(1))) / d.cell_mm);
    const double a = 0.5 * norm(cross(X(2) - X(0), X(3) - X(1)));
    area += a;
    mean_g += a * std::abs(gdeg[e]);
    max_g = std::max(max_g, std::abs(gdeg[e]));
    max_e = std::max(max_e, net.yarn_strain_max[e]);
    if (over[e] > 0) over_area += a;
  }
  {
    common::CsvWriter w(
        out_dir + "/elements.csv",
        {"element", "warp_index", "weft_index", "x_mm", "y_mm", "z_mm", "x_ref_mm", "y_ref_mm",
         "shear_angle_deg", "eps11", "eps22", "locking_exceedance_deg"});
    for (std::size_t e = 0; e < nc; ++e) {
      const Vec3 p = centroid(net.x, net.quads[e]), P = centroid(d.x_ref, net.quads[e]);
      w.row({static_cast<double>(e), static_cast<double>(net.cell_ij[e][0]),
             static_cast<double>(net.cell_ij[e][1]), p.x, p.y, p.z, P.x, P.y, gdeg[e], e11[e],
             e22[e], over[e]});
    }
    w.commit();
  }
  json s;
  s["status"] = "ok";
  s["method"] =
      "kinematic fishnet: inextensible yarns, free rotation at the crossovers, no mechanics, no "
      "tool loads";
  s["kind"] = scene.kind;
  s["scene"] = scene.file;
  s["effective_input"] = scene.input;  // validated, defaults filled in (wovenform check)
  s["tool"] = d.tool;
  s["nodes"] = net.x.size();
  s["elements"] = nc;
  s["requested_nodes"] = net.requested_nodes;
  s["unplaced_nodes"] = net.unplaced_nodes;
  s["failed_nodes"] = net.failed_nodes;
  s["cell_mm"] = d.cell_mm;
  s["depth_mm"] = std::isfinite(d.depth_mm) ? json(d.depth_mm) : json(nullptr);
  s["offset_mm"] = d.offset_mm;
  s["start_mm"] = {net.start.x, net.start.y, net.start.z};
  s["warp_start_direction"] = {net.warp_dir.x, net.warp_dir.y, net.warp_dir.z};
  s["weft_start_direction"] = {net.weft_dir.x, net.weft_dir.y, net.weft_dir.z};
  s["start_rotation_deg"] = d.rotation_rad * deg;
  s["max_shear_angle_deg"] = max_g;
  s["mean_abs_shear_angle_deg"] = mean_g / area;
  s["max_yarn_strain"] = max_e;
  s["draped_area_mm2"] = area;
  s["locking_angle_deg"] = lock * deg;
  s["locking_angle_source"] = lock_source;
  s["locking_exceedance_area_fraction"] = over_area / area;
  s["columns_not_applicable"] =
      "t11_N, t22_N (no mechanics) and wrinkle_indicator_deg (a net has no folds) are not written; "
      "eps11, eps22 are measured on the net (zero by construction, to round-off)";
  s["drape_time_s"] = d.drape_time_s;
  s["files"] = {"summary.json", "elements.csv"};
  if (scene.write_xdmf) {
    std::vector<std::vector<int>> cells;
    for (const auto& q : net.quads) cells.push_back({q[0], q[1], q[2], q[3]});
    common::XdmfWriter x(out_dir, "result", cells, net.x.size());
    // the mould at the end of its stroke, where the net lies on it
    std::vector<macro::Tool> mould;
    for (const auto& t : scene.model.tools)
      if (t.name == d.tool) mould.push_back(t);
    add_tool_surfaces(x, mould, net.x);
    const bool driven = mould.front().motion.kind == macro::ToolMotion::Kind::displacement;
    std::vector<double> xyz;
    for (const Vec3& p : net.x) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    x.add_step(0.0, xyz, {},
               {{"shear_angle_deg", gdeg},
                {"locking_exceedance_deg", over},
                {"eps11", e11},
                {"eps22", e22}},
               tool_offsets(mould, {driven ? mould.front().motion.amplitude : 0.0}));
    x.finish();
    s["files"].insert(s["files"].end(), {"result.xdmf", "result.h5"});
  }
  if (scene.write_png) {
    const double gmin = std::min(0.0, *std::min_element(gdeg.begin(), gdeg.end()));
    write_field_png(out_dir + "/shear_angle.png", net.x, net.quads, {}, gdeg,
                    {scene.kind + " drape (fishnet on " + d.tool + "): shear angle, max " +
                         to_string_g(std::round(max_g * 10) / 10) + " deg",
                     "shear angle (deg)", gmin, std::max(1.0, max_g), false, 1000, 800});
    const double omax = *std::max_element(over.begin(), over.end());
    write_field_png(out_dir + "/locking_exceedance.png", net.x, net.quads, {}, over,
                    {scene.kind + " drape: shear magnitude beyond the locking angle " +
                         to_string_g(std::round(lock * deg * 10) / 10) + " deg (" +
                         to_string_g(std::round(1000 * over_area / area) / 10) + " % of the area)",
                     "excess (deg)", 0, std::max(1.0, omax), false, 1000, 800});
    s["files"].insert(s["files"].end(), {"shear_angle.png", "locking_exceedance.png"});
  }
  if (!compare_form_dir.empty()) {
    const DrapeFormComparison c = compare_with_form(d, compare_form_dir, &scene.model.mesh);
    json cj;
    cj["form_dir"] = compare_form_dir;
    cj["grid"] =
        "the drape's cells; each takes the form element nearest to it (by matched_by), within "
        "match_mm";
    cj["matched_by"] = c.matched_by;
    cj["mean_position_gap_mm"] = c.mean_gap_mm;
    cj["max_position_gap_mm"] = c.max_gap_mm;
    cj["match_mm"] = c.match_mm;
    cj["drape_cells"] = nc;
    cj["matched_cells"] = c.matched;
    cj["matched_fraction"] = static_cast<double>(c.matched) / static_cast<double>(nc);
    cj["rms_diff_deg"] = c.rms_diff_deg;
    cj["max_abs_diff_deg"] = c.max_abs_diff_deg;
    cj["mean_diff_deg"] = c.mean_diff_deg;
    cj["difference"] = "form - drape";
    cj["max_abs_drape_deg"] = c.max_abs_drape_deg;
    cj["max_abs_form_deg"] = c.max_abs_form_deg;
    common::write_text_atomic(out_dir + "/drape_vs_form.json", cj.dump(2) + "\n");
    std::vector<double> diff(nc);
    double dmax = 1e-9, lo = 0, hi = 1;
    for (std::size_t e = 0; e < nc; ++e) {
      diff[e] = c.form_deg[e] - c.drape_deg[e];
      if (!std::isnan(diff[e])) dmax = std::max(dmax, std::abs(diff[e]));
      lo = std::min({lo, c.drape_deg[e], std::isnan(c.form_deg[e]) ? 0.0 : c.form_deg[e]});
      hi = std::max({hi, c.drape_deg[e], std::isnan(c.form_deg[e]) ? 0.0 : c.form_deg[e]});
    }
    write_panels_png(out_dir + "/drape_vs_form.png",
                     scene.kind + ": shear angle, drape (fishnet) vs form (FE), RMS difference " +
                         to_string_g(std::round(c.rms_diff_deg * 100) / 100) + " deg, max " +
                         to_string_g(std::round(c.max_abs_diff_deg * 10) / 10) + " deg on " +
                         std::to_string(c.matched) + " cells",
                     d.x_ref, net.quads,
                     {{"drape", "shear (deg)", &c.drape_deg, lo, hi},
                      {"form (resampled)", "shear (deg)", &c.form_deg, lo, hi},
                      {"form - drape", "diff (deg)", &diff, -dmax, dmax}});
    s["compare_form"] = cj;
    // the comparison as a report a user opens in a browser, beside the pictures it shows
    using compare::fmt;
    const std::string table = compare::html_table(
        {"drape cells", "matched", "matched by", "RMS form - drape (deg)", "max |form - drape| (deg)",
         "mean form - drape (deg)", "max |drape| (deg)", "max |form| (deg)", "mean position gap (mm)"},
        {{std::to_string(nc), std::to_string(c.matched), c.matched_by, fmt(c.rms_diff_deg), fmt(c.max_abs_diff_deg),
          fmt(c.mean_diff_deg), fmt(c.max_abs_drape_deg), fmt(c.max_abs_form_deg), fmt(c.mean_gap_mm)}});
    compare::write_report_html(
        out_dir + "/report.html", scene.kind + ": kinematic drape beside the finite-element result",
        "<p>Drape: fishnet on the tool <code>" + dj.value("tool", std::string("punch")) +
            "</code> (inextensible yarns, free rotation at the crossovers). Form: <code>" + compare_form_dir +
            "</code>, each drape cell compared with the nearest form element (" + c.matched_by + ").</p>",
        {{"Shear angle maps and their difference",
          table + "<p><img src=\"drape_vs_form.png\" style=\"max-width:100%\" alt=\"drape, form and form - drape\"></p>"},
         {"Locking-angle exceedance of the drape",
          "<p><img src=\"locking_exceedance.png\" style=\"max-width:60%\" alt=\"locking exceedance\"></p>"}});
    s["files"].insert(s["files"].end(), {"drape_vs_form.json", "drape_vs_form.png", "report.html"});
  }
  s["wall_time_s"] = common::seconds_since(t0);
  common::write_text_atomic(out_dir + "/summary.json", s.dump(2) + "\n");
  return s;
}

}  // namespace wovenform::pipelines
