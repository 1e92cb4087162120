#include "pipelines/meso_output.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "common/table_file.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"

namespace wovenform::pipelines {
namespace {
nlohmann::json weave_document(const std::string& path, const MesoRunOptions& o) {
  nlohmann::json doc =
      common::load_validated(path, common::schema_dir() + "/weave.schema.json");
  for (auto it = o.overrides.begin(); it != o.overrides.end(); ++it)
    doc["virtual_tests"][it.key()] = it.value();
  return doc;
}

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

void write_case_csv(const std::string& path, const meso::LoadCaseResult& c) {
  std::ostringstream s;
  if (c.name == "shear") {
    // C_Nmm from the work net of kinetic energy; C_reaction_Nmm from the reactions at the state
    s << "gamma_rad,shear_angle_deg,C_Nmm,C_reaction_Nmm\n";
    for (size_t i = 0; i < c.gamma_rad.size(); ++i)
      s << c.gamma_rad[i] << ',' << c.gamma_rad[i] * 180 / M_PI << ',' << c.couple_Nmm[i] << ','
        << (i < c.couple_reaction_Nmm.size() ? c.couple_reaction_Nmm[i] : c.couple_Nmm[i]) << '\n';
  } else {
    s << "eps11,eps22,T11_N,T22_N\n";
    for (size_t i = 0; i < c.eps11.size(); ++i)
      s << c.eps11[i] << ',' << c.eps22[i] << ',' << c.t11_N[i] << ',' << c.t22_N[i] << '\n';
  }
  common::write_text_atomic(path, s.str());
}
}  // namespace

std::string meso_input_hash(const std::string& weave_path, const MesoRunOptions& o) {
  nlohmann::json key;
  key["weave"] = weave_document(weave_path, o);
  key["weave"].erase("description");
  key["weave"].erase("source");
  key["density"] = o.density;
  key["version"] = WOVENFORM_VERSION;
  const std::string s = key.dump();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

nlohmann::json run_meso(const std::string& weave_path, const std::string& out_dir,
                        const MesoRunOptions& o) {
  namespace wm = wovenform::meso;
  const auto t0 = common::Clock::now();
  const nlohmann::json doc = weave_document(weave_path, o);
  const wm::WeaveSpec weave = wm::with_density(wm::weave_from_json(doc, weave_path), o.density);
  const wm::VirtualTestSpec spec = wm::virtual_tests_from_json(doc, weave_path);
  const wm::CellResult cell = wm::mesh_cell(weave, weave_path);
  const double mesh_s =
      common::seconds_since(t0);
  if (!(cell.checks.min_scaled_jacobian > 0.2 && cell.checks.periodic_complete))
    throw common::InputError(weave_path, "/mesh", "a cell that fails the mesh checks",
                             "a valid cell (run `wovenform mesh` for cell.json)");
  std::filesystem::create_directories(out_dir + "/cases");
  if (!o.quiet)
    std::cout << "meso: " << weave.name << " (" << o.density << "): " << cell.checks.nodes
              << " nodes, " << cell.checks.hexahedra << " hexahedra; "
              << spec.k_values.size() << " biaxial rays + shear on " << o.threads
              << " threads\n" << std::flush;
  std::mutex io;
  auto progress = [&](const std::string& name, const wm::IncrementReport& r) {
    if (o.quiet) return;
    std::lock_guard<std::mutex> lock(io);
    if (r.iterations > 0 || !r.converged)  // Newton
      std::printf("  %-14s increment %3d  load %.3f  %2d iterations  %6.1f s%s\n", name.c_str(),
                  r.increment, r.load_factor, r.iterations, r.wall_s,
                  r.converged ? "" : "  (not converged: cut back)");
    else  // explicit: a recorded state of the ramp
      std::printf("  %-14s state %3d  load %.3f  %6.1f s\n", name.c_str(), r.increment,
                  r.load_factor, r.wall_s);
    std::fflush(stdout);
  };
  const auto cases = wm::run_virtual_tests(cell.mesh, spec, o.threads, progress);
  if (!o.quiet)
    for (const auto& c : cases)
      if (!c.mirror_of.empty())
        std::printf("  %-14s the mirror image of %s (the cell maps onto itself with warp and weft "
                    "exchanged)\n", c.name.c_str(), c.mirror_of.c_str());
  nlohmann::json summary;
  summary["input"] = weave_path;
  summary["input_hash"] = meso_input_hash(weave_path, o);
  summary["weave"] = weave.name;
  summary["density"] = o.density;
  summary["nodes"] = cell.checks.nodes;
  summary["elements"] = cell.checks.hexahedra;
  summary["dof"] = cases.empty() ? 0 : cases[0].dof;
  summary["mesh_time_s"] = mesh_s;
  summary["threads"] = o.threads;
  summary["method"] =
      spec.method == wm::VirtualTestMethod::newton
          ? "implicit Newton (UMFPACK on the exact element tangent + contact tangent), contact "
            "pairs re-searched after every converged increment (contact continuation), cut-back "
            "on failure"
          : "explicit quasi-static (meso/solver/quasistatic_solver.hpp): central differences "
            "on the fluctuation about a yarn-net predictor (yarn mid-lines follow the drivers, "
            "sections turn with the fibre), fictitious mass from the Gershgorin bound at 0.8 of "
            "the stable step (raised when the tangent stiffens), smooth ramp, Underwood damping "
            "of the fluctuation about its moving average, contact pairs re-searched every few "
            "steps, a hold at the end load; a case stops when the damping takes more than 10 % "
            "of the work put in; the same route for the biaxial rays and the shear test";
  summary["load_cases"] = nlohmann::json::array();
  std::vector<std::string> failed;
  int increments = 0, iterations = 0;
  double max_pen = 0;
  for (const auto& c : cases) {
    summary["load_cases"].push_back(c.to_json());
    if (!c.ok) failed.push_back(c.name + ": " + c.diagnosis);
    increments += c.increments;
    iterations += c.newton_iterations;
    max_pen = std::max(max_pen, c.max_penetration_mm);
    write_case_csv(out_dir + "/cases/" + c.name + ".csv", c);
  }
  summary["increments"] = increments;
  summary["newton_iterations"] = iterations;
  summary["largest_penetration_mm"] = max_pen;
  std::string table_error;
  try {
    common::MaterialTables t = wm::assemble_tables(cell.mesh, spec, cases);
    t.provenance["source"] = "wovenform meso virtual tests";
    t.provenance["input"] = weave_path;
    t.provenance["input_hash"] = summary["input_hash"];
    t.provenance["version"] = WOVENFORM_VERSION;
    t.provenance["time"] = now_iso();
    t.provenance["density"] = o.density;
    if (!failed.empty()) t.provenance["failed_cases"] = std::to_string(failed.size());
    // Tables from a run with a failed case are kept under another name: `run` and users looking
    // for tables.h5 must not take them for a finished set.
    const std::string name = failed.empty() ? "tables" : "tables_partial";
    common::check_material_tables(t, out_dir + "/" + name + ".h5");
    common::write_tables_h5(out_dir + "/" + name + ".h5", t);
    std::filesystem::create_directories(out_dir + "/" + name + "_csv");
    common::write_tables_csv(out_dir + "/" + name + "_csv", t);
    summary["tables"] = name + ".h5";
    auto T = [&](double e1, double e2) { return t.t11_N(std::log1p(e1), std::log1p(e2)); };
    // Past the angle the shear reached the table only extrapolates: no couple to report (null).
    const double reached = t.c_Nmm.x_last();
    auto C = [&](double deg) -> nlohmann::json {
      const double g = deg * M_PI / 180;
      if (g > reached * (1 + 1e-9)) return nullptr;
      return t.c_Nmm(g);
    };
    summary["key_results"] = {
        {"T11_N_at_1pct_k0", T(0.01, 0.0)},
        {"T11_N_at_1pct_k1", T(0.01, 0.01)},
        {"T22_N_at_1pct_k1", t.t22_N(std::log1p(0.01), std::log1p(0.01))},
        {"C_Nmm_at_20deg", C(20)},
        {"C_Nmm_at_40deg", C(40)},
        {"C_Nmm_at_60deg", C(60)},
        {"shear_angle_reached_deg", reached * 180 / M_PI},
        {"tables_method", t.provenance["method"]},
        {"tension_potential", t.provenance["tension_potential"]}};
  } catch (const std::exception& e) {
    table_error = e.what();
    summary["tables_error"] = table_error;
  }
  summary["status"] = failed.empty() && table_error.empty() ? "ok" : "failed_cases";
  summary["wall_time_s"] =
      common::seconds_since(t0);
  common::write_text_atomic(out_dir + "/summary.json", summary.dump(2) + "\n");
  if (!o.quiet)
    std::cout << "meso: " << cases.size() << " load cases, " << failed.size() << " failed, "
              << summary["wall_time_s"].get<double>() << " s -> " << out_dir << "\n";
  if (!failed.empty() || !table_error.empty()) {
    std::string msg = "meso: ";
    for (const auto& f : failed) msg += "load case " + f + "; ";
    if (!table_error.empty()) msg += "tables not written: " + table_error;
    msg += " (other cases kept in " + out_dir + "/summary.json)";
    throw common::NumericalError(msg);
  }
  return summary;
}

}  // namespace wovenform::pipelines
