#include "common/table_file.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/csv.hpp"
#include "common/errors.hpp"
#include "common/h5_file.hpp"

namespace wovenform::common {

namespace {

constexpr const char* units_text =
    "mm, N, s, tonne, MPa; strain: log [-]; T11_N, T22_N: tension per yarn [N]; "
    "gamma_rad: shear angle [rad]; C_Nmm: shear couple per cell [N mm]";
constexpr double pi = 3.14159265358979323846;

const char* outside_name(Outside o) { return o == Outside::clamp ? "clamp" : "linear"; }

Outside outside_from(const std::string& s, const std::string& file, const std::string& where) {
  if (s == "clamp") return Outside::clamp;
  if (s == "linear") return Outside::linear;
  throw InputError(file, where, "\"" + s + "\"", "\"clamp\" or \"linear\"");
}

void remove_quietly(const std::string& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

}  // namespace

UniformGrid uniform_grid(const std::vector<double>& x, const std::string& file,
                         const std::string& where) {
  if (x.size() < 2)
    throw InputError(file, where, std::to_string(x.size()) + " grid points", "at least 2");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw InputError(file, where + " [" + std::to_string(i) + "]", to_string_g(x[i]),
                       "a finite number");
  const int n = static_cast<int>(x.size());
  const double x0 = x.front(), dx = (x.back() - x.front()) / (n - 1);
  if (!(dx > 0))
    throw InputError(file, where,
                     "a grid from " + to_string_g(x.front()) + " to " + to_string_g(x.back()),
                     "an increasing grid");
  const double tol =
      1e-9 * std::max({std::abs(x.front()), std::abs(x.back()), x.back() - x.front()});
  for (int i = 0; i < n; ++i) {
    const double expect = x0 + i * dx;
    if (std::abs(x[static_cast<std::size_t>(i)] - expect) > tol)
      throw InputError(file, where + " [" + std::to_string(i) + "]",
                       to_string_g(x[static_cast<std::size_t>(i)]),
                       "a uniform grid (" + to_string_g(expect) + " from start " + to_string_g(x0) +
                           " and spacing " + to_string_g(dx) + "; resample the table)");
  }
  return {x0, dx, n};
}

void write_tables_h5(const std::string& path, const MaterialTables& t) {
  if (t.t11_N.nx() != t.t22_N.nx() || t.t11_N.ny() != t.t22_N.ny() ||
      t.t11_N.x0() != t.t22_N.x0() || t.t11_N.dx() != t.t22_N.dx() ||
      t.t11_N.y0() != t.t22_N.y0() || t.t11_N.dy() != t.t22_N.dy())
    throw std::invalid_argument(path + ": T11 and T22 must share one strain grid");
  if (t.t11_N.below() != t.t22_N.below() || t.t11_N.above() != t.t22_N.above())
    throw std::invalid_argument(path + ": T11 and T22 must share one outside policy");
  const std::string tmp = partial_path(path);
  try {
    H5File f(tmp, H5File::Mode::truncate);
    const auto nx = static_cast<std::size_t>(t.t11_N.nx()),
               ny = static_cast<std::size_t>(t.t11_N.ny());
    f.create_group("/tension");
    f.create_group("/shear");
    f.write("/tension/strain_warp", t.t11_N.grid_x(), {nx});
    f.write("/tension/strain_weft", t.t11_N.grid_y(), {ny});
    f.write("/tension/T11_N", t.t11_N.values(), {nx, ny});
    f.write("/tension/T22_N", t.t22_N.values(), {nx, ny});
    f.write("/shear/gamma_rad", t.c_Nmm.grid(), {t.c_Nmm.size()});
    f.write("/shear/C_Nmm", t.c_Nmm.values(), {t.c_Nmm.size()});
    f.set_attribute("/", "warp_spacing_mm", t.warp_spacing_mm);
    f.set_attribute("/", "weft_spacing_mm", t.weft_spacing_mm);
    f.set_attribute("/", "units", std::string(units_text));
    for (const auto& [k, v] : t.provenance) f.set_attribute("/", "provenance_" + k, v);
    f.set_attribute("/tension", "below", std::string(outside_name(t.t11_N.below())));
    f.set_attribute("/tension", "above", std::string(outside_name(t.t11_N.above())));
    f.set_attribute("/shear", "below", std::string(outside_name(t.c_Nmm.below())));
    f.set_attribute("/shear", "above", std::string(outside_name(t.c_Nmm.above())));
    f.close();
    commit_partial(path);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
}

MaterialTables read_tables_h5(const std::string& path) {
  H5File f(path, H5File::Mode::read);
  auto read_1d = [&](const std::string& name) {
    std::vector<std::size_t> d;
    auto v = f.read_doubles(name, &d);
    if (d.size() != 1)
      throw InputError(path, name, "a dataset of rank " + std::to_string(d.size()),
                       "a 1-D dataset");
    return v;
  };
  auto policy = [&](const std::string& group, const char* which, Outside dflt) {
    if (!f.has_attribute(group, which)) return dflt;
    return outside_from(f.attribute_string(group, which), path, group + " attribute " + which);
  };
  const auto gx = uniform_grid(read_1d("/tension/strain_warp"), path, "/tension/strain_warp");
  const auto gy = uniform_grid(read_1d("/tension/strain_weft"), path, "/tension/strain_weft");
  const Outside tb = policy("/tension", "below", Outside::clamp);
  const Outside ta = policy("/tension", "above", Outside::linear);
  MaterialTables t;
  for (const char* name : {"/tension/T11_N", "/tension/T22_N"}) {
    std::vector<std::size_t> d;
    auto z = f.read_doubles(name, &d);
    if (d !=
        std::vector<std::size_t>{static_cast<std::size_t>(gx.n), static_cast<std::size_t>(gy.n)})
      throw InputError(
          path, name,
          "shape " + (d.size() == 2 ? std::to_string(d[0]) + " x " + std::to_string(d[1])
                                    : "of rank " + std::to_string(d.size())),
          "shape " + std::to_string(gx.n) + " x " + std::to_string(gy.n) +
              " (strain_warp x strain_weft)");
    Table2D tab(gx.x0, gx.dx, gx.n, gy.x0, gy.dx, gy.n, std::move(z), tb, ta, path + " " + name);
    (std::string(name) == "/tension/T11_N" ? t.t11_N : t.t22_N) = std::move(tab);
  }
  const auto gg = uniform_grid(read_1d("/shear/gamma_rad"), path, "/shear/gamma_rad");
  auto c = read_1d("/shear/C_Nmm");
  if (c.size() != static_cast<std::size_t>(gg.n))
    throw InputError(path, "/shear/C_Nmm", std::to_string(c.size()) + " values",
                     std::to_string(gg.n) + " (one per /shear/gamma_rad point)");
  t.c_Nmm = Table1D(gg.x0, gg.dx, std::move(c), policy("/shear", "below", Outside::clamp),
                    policy("/shear", "above", Outside::linear), path + " /shear/C_Nmm");
  t.warp_spacing_mm = f.attribute_double("/", "warp_spacing_mm");
  t.weft_spacing_mm = f.attribute_double("/", "weft_spacing_mm");
  const std::string prefix = "provenance_";
  for (const auto& name : f.attribute_names("/"))
    if (name.rfind(prefix, 0) == 0)
      t.provenance[name.substr(prefix.size())] = f.attribute_string("/", name);
  check_material_tables(t, path);
  return t;
}

void write_tables_csv(const std::string& dir, const MaterialTables& t) {
  const std::string d = dir + "/";
  {
    CsvWriter w(d + "tension.csv", {"eps_warp", "eps_weft", "T11_N", "T22_N"}, 17);
    const auto gx = t.t11_N.grid_x(), gy = t.t11_N.grid_y();
    for (int i = 0; i < t.t11_N.nx(); ++i)
      for (int j = 0; j < t.t11_N.ny(); ++j)
        w.row({gx[static_cast<std::size_t>(i)], gy[static_cast<std::size_t>(j)], t.t11_N.at(i, j),
               t.t22_N.at(i, j)});
    w.commit();
  }
  {
    CsvWriter w(d + "shear.csv", {"gamma_rad", "shear_angle_deg", "C_Nmm"}, 17);
    const auto g = t.c_Nmm.grid();
    for (std::size_t i = 0; i < g.size(); ++i)
      w.row({g[i], g[i] * 180.0 / pi, t.c_Nmm.values()[i]});
    w.commit();
  }
  write_text_atomic(d + "tables.json", tables_json(t).dump(2) + "\n");
}

nlohmann::json tables_json(const MaterialTables& t) {
  return {{"warp_spacing_mm", t.warp_spacing_mm},
          {"weft_spacing_mm", t.weft_spacing_mm},
          {"units", units_text},
          {"tension",
           {{"below", outside_name(t.t11_N.below())}, {"above", outside_name(t.t11_N.above())}}},
          {"shear",
           {{"below", outside_name(t.c_Nmm.below())}, {"above", outside_name(t.c_Nmm.above())}}},
          {"provenance", t.provenance}};
}

MaterialTables read_tables_csv(const std::string& dir) {
  const std::string tension_path = dir + "/tension.csv", shear_path = dir + "/shear.csv",
                    meta_path = dir + "/tables.json";
  static const nlohmann::json policy_schema = {
      {"type", "object"},
      {"properties",
       {{"below", {{"enum", {"clamp", "linear"}}, {"default", "clamp"}}},
        {"above", {{"enum", {"clamp", "linear"}}, {"default", "linear"}}}}},
      {"default", nlohmann::json::object()}};
  static const nlohmann::json meta_schema = {
      {"type", "object"},
      {"required", {"warp_spacing_mm", "weft_spacing_mm"}},
      {"properties",
       {{"warp_spacing_mm", {{"type", "number"}, {"exclusiveMinimum", 0}}},
        {"weft_spacing_mm", {{"type", "number"}, {"exclusiveMinimum", 0}}},
        {"units", {{"type", "string"}}},
        {"tension", policy_schema},
        {"shear", policy_schema},
        {"provenance",
         {{"type", "object"},
          {"additionalProperties", {{"type", "string"}}},
          {"default", nlohmann::json::object()}}}}}};
  const auto meta = validate(parse_json_file(meta_path), meta_schema, meta_path);
  auto policy = [](const std::string& s) {
    return s == "clamp" ? Outside::clamp : Outside::linear;
  };

  const CsvTable tc = read_csv(tension_path);
  const auto ew = column_as_double(tc, "eps_warp", tension_path);
  const auto ef = column_as_double(tc, "eps_weft", tension_path);
  auto t11 = column_as_double(tc, "T11_N", tension_path);
  auto t22 = column_as_double(tc, "T22_N", tension_path);
  // Rows run over the weft strain fastest: the first nx*... rows share eps_warp[0].
  std::size_t ny = 1;
  while (ny < ef.size() && ew[ny] == ew[0]) ++ny;
  if (ef.empty() || ef.size() % ny != 0)
    throw InputError(
        tension_path, "line 2", std::to_string(ef.size()) + " rows",
        "a full grid: rows with eps_weft varying fastest, a multiple of " + std::to_string(ny));
  const std::size_t nx = ef.size() / ny;
  std::vector<double> gx(nx), gy(ef.begin(), ef.begin() + static_cast<long>(ny));
  for (std::size_t i = 0; i < nx; ++i) {
    gx[i] = ew[i * ny];
    for (std::size_t j = 0; j < ny; ++j) {
      const std::size_t r = i * ny + j;
      if (ew[r] != gx[i] || ef[r] != gy[j])
        throw InputError(
            tension_path, "line " + std::to_string(r + 2),
            "(eps_warp, eps_weft) = (" + to_string_g(ew[r]) + ", " + to_string_g(ef[r]) + ")",
            "(" + to_string_g(gx[i]) + ", " + to_string_g(gy[j]) +
                "): a full grid, eps_weft varying fastest");
    }
  }
  const auto ux = uniform_grid(gx, tension_path, "column eps_warp");
  const auto uy = uniform_grid(gy, tension_path, "column eps_weft");
  const Outside tb = policy(meta["tension"]["below"]), ta = policy(meta["tension"]["above"]);
  MaterialTables t;
  t.t11_N = Table2D(ux.x0, ux.dx, ux.n, uy.x0, uy.dx, uy.n, std::move(t11), tb, ta,
                    tension_path + " T11_N");
  t.t22_N = Table2D(ux.x0, ux.dx, ux.n, uy.x0, uy.dx, uy.n, std::move(t22), tb, ta,
                    tension_path + " T22_N");

  const CsvTable sc = read_csv(shear_path);
  const auto ug =
      uniform_grid(column_as_double(sc, "gamma_rad", shear_path), shear_path, "column gamma_rad");
  t.c_Nmm = Table1D(ug.x0, ug.dx, column_as_double(sc, "C_Nmm", shear_path),
                    policy(meta["shear"]["below"]), policy(meta["shear"]["above"]),
                    shear_path + " C_Nmm");
  t.warp_spacing_mm = meta["warp_spacing_mm"].get<double>();
  t.weft_spacing_mm = meta["weft_spacing_mm"].get<double>();
  t.provenance = meta["provenance"].get<std::map<std::string, std::string>>();
  check_material_tables(t, dir);
  return t;
}

}  // namespace wovenform::common
