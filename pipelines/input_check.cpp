#include "pipelines/input_check.hpp"

#include <filesystem>

#include "common/config.hpp"
#include "common/errors.hpp"
#include "common/table_file.hpp"
#include "macro/scenes/scene.hpp"
#include "pipelines/meso_output.hpp"
#include "pipelines/run_pipeline.hpp"

namespace wovenform::pipelines {
namespace fs = std::filesystem;

namespace {

/// Top-level keys that only one kind of JSON input has (data/schemas/*.schema.json), in the
/// order they are tried.
struct KindKeys {
  const char* kind;
  std::vector<const char*> keys;
};
const std::vector<KindKeys>& kind_keys() {
  static const std::vector<KindKeys> k{
      {"scene", {"kind", "process", "blank", "tools", "solver", "output", "drape"}},
      {"weave", {"pattern", "warp", "weft", "element", "contact", "identification", "gap_mm"}},
      {"pipeline", {"weave", "scene", "compare", "cache_dir"}}};
  return k;
}

bool is_tables_json(const fs::path& p) { return p.filename() == "tables.json"; }

/// The table set at `path` read as `form`, `compare` and `run` read one.
common::MaterialTables read_table_set(const std::string& path) {
  const fs::path p(path);
  if (std::error_code ec; fs::is_directory(p, ec)) return common::read_tables_csv(path);
  if (is_tables_json(p)) return common::read_tables_csv(p.parent_path().string());
  if (p.extension() == ".h5") return common::read_tables_h5(path);
  throw common::InputError(path, "/",
                           fs::exists(p) ? "a file that is neither" : "no such file or directory",
                           "a table set: a .h5 file, a CSV table directory (tension.csv, "
                           "shear.csv, tables.json) or its tables.json");
}

nlohmann::json grid_json(double first, double step, int points) {
  return {{"first", first}, {"last", first + step * (points - 1)}, {"points", points}};
}

}  // namespace

const std::vector<std::string>& input_kinds() {
  static const std::vector<std::string> k{"scene", "weave", "pipeline", "tables"};
  return k;
}

std::string detect_input_kind(const std::string& path) {
  const fs::path p(path);
  if (std::error_code ec; fs::is_directory(p, ec) || p.extension() == ".h5" || is_tables_json(p))
    return "tables";
  const nlohmann::json doc = common::parse_json_file(path);  // missing or malformed: its message
  if (doc.is_object())
    for (const auto& [kind, keys] : kind_keys())
      for (const char* key : keys)
        if (doc.contains(key)) return kind;
  std::string value = doc.is_object() ? "an object with none of the keys that tell"
                                      : std::string("JSON of type ") + doc.type_name();
  throw common::InputError(path, "/", value,
                           "a scene (key \"kind\"), a weave (\"pattern\") or a pipeline "
                           "(\"weave\" and \"scene\"); or give --kind scene|weave|pipeline|tables");
}

nlohmann::json effective_input(const std::string& path, const std::string& kind) {
  if (kind == "scene") return macro::load_scene(path).input;
  if (kind == "weave") return load_meso_inputs(path, MesoRunOptions{}).doc;
  if (kind == "pipeline") return load_pipeline(path).doc;
  if (kind == "tables") {
    const common::MaterialTables t = read_table_set(path);
    nlohmann::json j = common::tables_json(t);
    j["grids"] = {
        {"strain_warp", grid_json(t.t11_N.x0(), t.t11_N.dx(), t.t11_N.nx())},
        {"strain_weft", grid_json(t.t11_N.y0(), t.t11_N.dy(), t.t11_N.ny())},
        {"gamma_rad", grid_json(t.c_Nmm.x0(), t.c_Nmm.dx(), static_cast<int>(t.c_Nmm.size()))}};
    return j;
  }
  std::string kinds;
  for (const auto& k : input_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  throw common::InputError(path, "--kind", "\"" + kind + "\"", "one of " + kinds);
}

}  // namespace wovenform::pipelines
