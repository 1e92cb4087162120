#pragma once
/// `wovenform check`'s work: which kind of input a file is, and the input as the command that
/// reads it would run it (validated, every schema default filled in), without running anything.
///   scene     `form` / `drape` SCENE.json   (scene.schema.json, then the scene is built: tools,
///                                            blank, material tables)
///   weave     `mesh` / `meso` / `identify`  (weave.schema.json, geometry and virtual tests)
///   pipeline  `run` PIPELINE.json           (pipeline.schema.json, its weave, scene, datasets)
///   tables    a table set: a .h5 file, a CSV table directory, or its tables.json
/// Errors are the reading command's own InputError (exit 2): file, JSON pointer, value, expected.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace wovenform::pipelines {

/// "scene", "weave", "pipeline", "tables".
const std::vector<std::string>& input_kinds();

/// The kind of `path`: a directory, a .h5 file or a file named tables.json is a table set;
/// otherwise the JSON object's top-level keys tell ("kind", "process", ...: scene; "pattern",
/// "warp", ...: weave; "weave", "scene", ...: pipeline). InputError naming the file when it is
/// missing, malformed or none of these.
std::string detect_input_kind(const std::string& path);

/// The effective input of `path` read as `kind` (one of input_kinds()): the validated document
/// with its defaults; for a table set, its tables.json as written by write_tables_csv (outside
/// policies filled in) with the grids of the tables read.
nlohmann::json effective_input(const std::string& path, const std::string& kind);

}  // namespace wovenform::pipelines
