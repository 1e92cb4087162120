#include "pipelines/run_pipeline.hpp"

#include <filesystem>
#include <iostream>
#include <optional>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/directory_lock.hpp"
#include "common/errors.hpp"
#include "common/mpi_ranks.hpp"
#include "common/stopwatch.hpp"
#include "common/table_file.hpp"
#include "pipelines/compare/dataset.hpp"
#include "pipelines/compare/report.hpp"
#include "pipelines/form_output.hpp"
#include "pipelines/meso_output.hpp"

namespace wovenform::pipelines {
namespace fs = std::filesystem;

namespace {
MesoRunOptions meso_options(const nlohmann::json& p, int threads) {
  MesoRunOptions mo;
  mo.density = p["density"];
  mo.threads = threads > 0 ? threads : 2;
  mo.quiet = true;
  mo.overrides = p["virtual_tests"];
  return mo;
}
}  // namespace

PipelineInputs load_pipeline(const std::string& pipeline_path) {
  PipelineInputs in;
  in.doc = common::load_validated(pipeline_path, common::schema_dir() + "/pipeline.schema.json");
  const nlohmann::json& p = in.doc;
  const fs::path base = fs::absolute(pipeline_path).parent_path();
  auto resolve = [&](const std::string& s) { return (base / s).lexically_normal().string(); };
  in.weave = resolve(p["weave"]);
  in.scene = resolve(p["scene"]);
  for (const auto& [key, path] : {std::pair{"/weave", in.weave}, std::pair{"/scene", in.scene}})
    if (std::error_code ec; !fs::is_regular_file(path, ec))
      throw common::InputError(pipeline_path, key, path, "an existing file");
  try {
    (void)meso_weave_document(in.weave, meso_options(p, 0));  // the weave with the overrides
  } catch (const common::InputError& e) {
    if (p["virtual_tests"].empty()) throw;
    // the overrides are the pipeline's: its file is the one to edit
    throw common::InputError(pipeline_path +
                             ": its /virtual_tests overrides on the weave: " + e.what());
  }
  (void)common::load_validated(in.scene, common::schema_dir() + "/scene.schema.json");
  for (std::size_t i = 0; i < p["compare"].size(); ++i) {
    const std::string name = p["compare"][i];
    try {
      (void)compare::load_dataset(name);
    } catch (const common::InputError& e) {
      throw common::InputError(pipeline_path, "/compare/" + std::to_string(i), "\"" + name + "\"",
                               std::string("a dataset name or CSV file (") + e.what() + ")");
    }
  }
  return in;
}

nlohmann::json run_pipeline(const std::string& pipeline_path, const std::string& out_dir,
                            int threads, bool quiet) {
  using common::Clock;
  using common::seconds_since;
  const auto t0 = Clock::now();
  const PipelineInputs in = load_pipeline(pipeline_path);
  const nlohmann::json& p = in.doc;
  const std::string &weave = in.weave, &scene = in.scene;
  // Under mpirun the other ranks only help with the meso stage: rank 0 writes everything.
  const bool root = common::ranks::root();
  std::optional<common::DirectoryLock> lock;
  if (root) {
    lock.emplace(out_dir);                           // one run per directory (a second one exits 2)
    fs::remove(fs::path(out_dir) / "summary.json");  // the mark of a finished run goes first
  }
  nlohmann::json summary;
  summary["input"] = pipeline_path;
  summary["effective_input"] = p;  // validated, defaults filled in (wovenform check)
  summary["stages"] = nlohmann::json::array();
  auto stage = [&](const std::string& name, const std::string& line, double s) {
    summary["stages"].push_back({{"stage", name}, {"detail", line}, {"wall_time_s", s}});
    if (!quiet)
      std::cout << "[run] " << name << ": " << line << " (" << compare::fmt(s, 3) << " s)\n"
                << std::flush;
  };

  // 1. tables, cached by the hash of the weave input.
  auto t = Clock::now();
  const MesoRunOptions mo = meso_options(p, threads);
  const std::string hash = meso_input_hash(weave, mo);
  const fs::path cache =
      fs::absolute(fs::path(out_dir)).parent_path() / p["cache_dir"].get<std::string>() / hash;
  const std::string tables = (cache / "tables.h5").string();
  bool reused = false;
  if (fs::exists(tables) && fs::exists(cache / "summary.json")) {
    try {
      const auto s = common::parse_json_file((cache / "summary.json").string());
      reused = s.is_object() && s.value("status", "") == "ok" && s.value("input_hash", "") == hash;
    } catch (const common::InputError&) {
      // a damaged summary (a power cut after its rename) only means the tables are computed again
    } catch (const nlohmann::json::exception&) {  // a status or hash that is not a string
    }
  }
  if (common::ranks::size() > 1) {  // rank 0's finding, for every rank
    std::string r = reused ? "1" : "0";
    common::ranks::broadcast(r);
    reused = r == "1";
    if (reused) common::ranks::mark_others_done();  // no meso stage: nothing to wait for
  }
  if (!reused) run_meso(weave, cache.string(), mo);  // throws (exit 3) if a case fails
  if (!root) return nlohmann::json();
  stage("tables", (reused ? "reused " : "computed ") + tables, seconds_since(t));
  summary["tables"] = tables;
  summary["tables_hash"] = hash;
  summary["tables_reused"] = reused;

  // 2. forming scene with the computed tables.
  t = Clock::now();
  const nlohmann::json sc = scene_with_tables(scene, tables);
  const std::string scene_out = (fs::path(out_dir) / "scene.json").string();
  common::write_text_atomic(scene_out, sc.dump(2) + "\n");
  const nlohmann::json form = run_form(scene_out, out_dir + "/form", threads, quiet);
  stage("form", "status " + form.value("status", std::string("?")) + " -> " + out_dir + "/form",
        seconds_since(t));
  summary["form"] = form;

  // 3. comparison with stored data.
  if (!p["compare"].empty()) {
    t = Clock::now();
    const auto mt = common::read_tables_h5(tables);
    const auto c = compare::write_compare_outputs(out_dir + "/compare", tables, mt,
                                                  p["compare"].get<std::vector<std::string>>());
    stage("compare", "datasets " + p["compare"].dump() + " -> " + out_dir + "/compare", seconds_since(t));
    summary["compare"] = c;
  }
  summary["status"] = "ok";
  summary["wall_time_s"] = seconds_since(t0);
  common::write_text_atomic(out_dir + "/summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace wovenform::pipelines
