#pragma once
/// Scenes: a JSON file (data/schemas/scene.schema.json) turned into a Model and solver settings.
/// Kinds: square_box, hemisphere, picture_frame, bias_extension, general (blank + tools).
#include <nlohmann/json.hpp>
#include <string>

#include "macro/solver/explicit_solver.hpp"

namespace wovenform::macro {

struct Scene {
  std::string kind;
  std::string file;           ///< the scene file, for messages
  nlohmann::json input;       ///< the validated input with defaults filled in
  Model model;
  SolverSettings solver;
  bool write_xdmf = true, write_png = true;
  double wrinkle_threshold_deg = 30;
  /// Test geometry for post-processing (picture frame: frame side; bias extension: W, H).
  double frame_mm = 0, specimen_width_mm = 0, specimen_length_mm = 0;
};

/// Reads, validates and builds a scene. InputError names the file and the JSON pointer.
Scene load_scene(const std::string& path);
/// Builds a scene from an already-parsed document (`file` for messages and relative paths).
Scene build_scene(const nlohmann::json& doc, const std::string& file);

/// Material from the scene's "material" object (tables file or inline laws).
WovenMaterial load_material(const nlohmann::json& material, const std::string& scene_file);

}  // namespace wovenform::macro
