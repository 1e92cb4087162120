#include "pipelines/meso_output.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "common/mpi_ranks.hpp"
#include "common/stopwatch.hpp"
#include "common/table_file.hpp"
#include "meso/geometry/weave_spec.hpp"
#include "meso/mesh/cell_mesh.hpp"
#include "meso/virtual_tests/virtual_tests.hpp"
#include "pipelines/compare/report.hpp"
#include "pipelines/meso_case_store.hpp"

namespace wovenform::pipelines {
nlohmann::json meso_weave_document(const std::string& path, const MesoRunOptions& o) {
  if (o.overrides.empty())
    return common::load_validated(path, common::schema_dir() + "/weave.schema.json");
  // The overrides are validated with the weave: applied after, a wrong type reached the
  // reader as an uncaught type error (exit 1).
  const nlohmann::json schema =
      common::parse_json_file(common::schema_dir() + "/weave.schema.json");
  nlohmann::json raw = common::parse_json_file(path);
  // Not an object (or its virtual_tests not one): the weave's own error, without the overrides.
  if (!raw.is_object() || (raw.contains("virtual_tests") && !raw["virtual_tests"].is_object()))
    return common::validate(raw, schema, path);
  if (!o.overrides.is_object())
    throw common::InputError(path, "/virtual_tests",
                             "overrides " + o.overrides.dump().substr(0, 40),
                             "an object of virtual_tests keys");
  for (auto it = o.overrides.begin(); it != o.overrides.end(); ++it)
    raw["virtual_tests"][it.key()] = it.value();
  return common::validate(raw, schema,
                          path + " (with the overrides " + o.overrides.dump().substr(0, 80) + ")");
}

namespace {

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
  key["weave"] = meso_weave_document(weave_path, o);
  key["weave"].erase("description");
  key["weave"].erase("source");
  key["density"] = o.density;
  key["version"] = WOVENFORM_VERSION;
  return input_hash(key);
}

MesoInputs load_meso_inputs(const std::string& weave_path, const MesoRunOptions& o) {
  namespace wm = wovenform::meso;
  MesoInputs in;
  in.doc = meso_weave_document(weave_path, o);
  const wm::WeaveSpec file = wm::weave_from_json(in.doc, weave_path);
  in.weave = wm::with_density(file, o.density);
  in.spec = wm::virtual_tests_from_json(in.doc, weave_path);
  in.steps_factor = wm::explicit_steps_factor(file.mesh.elements_between_crossovers,
                                              in.weave.mesh.elements_between_crossovers);
  wm::scale_explicit_steps(in.spec, in.steps_factor);
  return in;
}

nlohmann::json run_meso(const std::string& weave_path, const std::string& out_dir,
                        const MesoRunOptions& o) {
  namespace wm = wovenform::meso;
  const auto t0 = common::Clock::now();
  const MesoInputs in = load_meso_inputs(weave_path, o);
  const nlohmann::json& doc = in.doc;
  const wm::WeaveSpec& weave = in.weave;
  const wm::VirtualTestSpec& spec = in.spec;
  const wm::CellResult cell = wm::mesh_cell(weave, weave_path);
  const double mesh_s =
      common::seconds_since(t0);
  if (!(cell.checks.min_scaled_jacobian > 0.2 && cell.checks.periodic_complete))
    throw common::InputError(weave_path, "/mesh", "a cell that fails the mesh checks",
                             "a valid cell (run `wovenform mesh` for cell.json)");
  // Under mpirun the other ranks compute their share of the cases and send it to rank 0,
  // which alone touches the output directory.
  if (!common::ranks::root()) {
    (void)wm::run_virtual_tests(cell.mesh, spec, o.threads, {}, {});
    return nlohmann::json();
  }
  // One run per directory: a second one would write the same files and cases under it.
  const common::DirectoryLock lock(out_dir);
  // What marks a finished run (summary.json, tables.h5) goes first: a run killed from here on
  // must not leave the previous run's marks beside its own half-written files.
  for (const char* mark : {"summary.json", "tables.h5", "tables_partial.h5"})
    std::filesystem::remove(out_dir + "/" + mark);
  for (const char* dir : {"tables_csv", "tables_partial_csv"})
    std::filesystem::remove_all(out_dir + "/" + dir);
  std::filesystem::create_directories(out_dir + "/cases");
  const int n_ranks = common::ranks::size();
  if (!o.quiet)
    std::cout << "meso: " << weave.name << " (" << o.density << "): " << cell.checks.nodes
              << " nodes, " << cell.checks.hexahedra << " hexahedra; "
              << spec.k_values.size() << " biaxial rays + shear on "
              << (n_ranks > 1 ? std::to_string(n_ranks) + " MPI ranks of " : std::string())
              << o.threads << (o.threads == 1 ? " thread\n" : " threads\n") << std::flush;
  std::mutex io;
  // Finished cases of an earlier run into this directory with the same inputs are reused; each
  // case computed now is kept as soon as it ends.
  const MesoCaseStore store(out_dir + "/cases", doc, o.density);
  std::set<std::string> reused;
  wm::CaseReuse reuse;
  reuse.find = [&](const std::string& name, double k) {
    std::string note;
    auto r = store.find(name, k, &note);
    if (r) reused.insert(name);
    if (!o.quiet && (r || !note.empty())) {
      const std::string line =
          r ? "reused: finished by an earlier run with the same inputs (" + store.path(name) + ")"
            : "computed again: " + note;
      std::printf("  %-14s %s\n", name.c_str(), line.c_str());
    }
    return r;
  };
  reuse.finished = [&](const wm::LoadCaseResult& r) {
    store.keep(r);
    if (o.quiet) return;
    std::lock_guard<std::mutex> guard(io);
    std::printf("  %-14s finished in %.1f s (run %s), kept in %s\n", r.name.c_str(), r.wall_s,
                common::format_duration(common::seconds_since(t0)).c_str(),
                store.path(r.name).c_str());
    std::fflush(stdout);
  };
  auto progress = [&](const std::string& name, const wm::IncrementReport& r) {
    if (o.quiet) return;
    std::lock_guard<std::mutex> guard(io);
    if (r.iterations > 0 || !r.converged)  // Newton
      std::printf("  %-14s increment %3d  load %.3f  %2d iterations  %6.1f s%s\n", name.c_str(),
                  r.increment, r.load_factor, r.iterations, r.wall_s,
                  r.converged ? "" : "  (not converged: cut back)");
    else  // explicit: a recorded state of the ramp, and the case's time left at its mean rate
          // so far (the adaptive drive slows where the cell lags: a lower bound then)
      std::printf("  %-14s state %3d  load %.3f  %6.1f s  (%s)\n", name.c_str(), r.increment,
                  r.load_factor, r.wall_s,
                  r.load_factor >= 1 ? "at the end load"
                  : r.load_factor > 0
                      ? ("~" + common::format_duration(r.wall_s * (1 - r.load_factor) /
                                                       r.load_factor) +
                         " left at this rate").c_str()
                      : "starting");
    std::fflush(stdout);
  };
  const auto cases = wm::run_virtual_tests(cell.mesh, spec, o.threads, progress, reuse);
  if (!o.quiet)
    for (const auto& c : cases)
      if (!c.mirror_of.empty())
        std::printf("  %-14s the mirror image of %s (the cell maps onto itself with warp and weft "
                    "exchanged)\n", c.name.c_str(), c.mirror_of.c_str());
  nlohmann::json summary;
  summary["input"] = weave_path;
  summary["effective_input"] = doc;  // validated, defaults and overrides in (wovenform check)
  summary["input_hash"] = meso_input_hash(weave_path, o);
  summary["weave"] = weave.name;
  summary["density"] = o.density;
  summary["explicit_steps_factor"] = in.steps_factor;
  summary["nodes"] = cell.checks.nodes;
  summary["elements"] = cell.checks.hexahedra;
  summary["dof"] = cases.empty() ? 0 : cases[0].dof;
  summary["mesh_time_s"] = mesh_s;
  summary["section_fit"] = cell.fit.to_json();
  summary["threads"] = o.threads;
  summary["mpi_ranks"] = n_ranks;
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
  int n_reused = 0;
  for (const auto& c : cases) {
    // A mirror costs nothing either way; it is reused when the ray it mirrors is.
    const bool was_reused = reused.count(c.mirror_of.empty() ? c.name : c.mirror_of) > 0;
    n_reused += was_reused && c.mirror_of.empty();
    nlohmann::json cj = c.to_json();
    cj["reused"] = was_reused;
    summary["load_cases"].push_back(std::move(cj));
    if (!c.ok) failed.push_back(c.name + ": " + c.diagnosis);
    increments += c.increments;
    iterations += c.newton_iterations;
    max_pen = std::max(max_pen, c.max_penetration_mm);
    write_case_csv(out_dir + "/cases/" + c.name + ".csv", c);
  }
  summary["cases_reused"] = n_reused;  // computed cases taken from an earlier run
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
    // Sections the mesher changed to weave the fabric: the tables are those of the cell used.
    if (cell.fit.scale != 1) t.provenance["section_fit"] = cell.fit.to_json().dump();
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
    std::cout << "meso: " << cases.size() << " load cases (" << n_reused << " reused), "
              << failed.size() << " failed, "
              << common::format_duration(summary["wall_time_s"].get<double>()) << " -> "
              << out_dir << "\n";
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
