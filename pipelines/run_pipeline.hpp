#pragma once
/// `wovenform run PIPELINE.json [-o DIR]`: weave -> tables -> forming scene -> comparison, one
/// progress line per stage. Tables are cached under <cache_dir>/<hash of the weave input>/ (the
/// hash of meso_input_hash), so a second run reuses them. Writes DIR/meso (or a link to the
/// cache in summary.json), DIR/scene.json (the scene with the computed tables), DIR/form/,
/// DIR/compare/ and DIR/summary.json.
#include <nlohmann/json.hpp>
#include <string>

namespace wovenform::pipelines {

/// A pipeline's inputs, every one checked before any stage runs (a bad scene or dataset name
/// used to be found only after the virtual tests, minutes or hours in).
struct PipelineInputs {
  nlohmann::json doc;        ///< the pipeline, validated, defaults filled
  std::string weave, scene;  ///< their paths, resolved against the pipeline's directory
};
/// Validates the pipeline file, the weave (with the pipeline's virtual_tests overrides) and the
/// scene against their schemas and looks the compare datasets up. InputError naming the file
/// and the pointer (exit 2).
PipelineInputs load_pipeline(const std::string& pipeline_path);

nlohmann::json run_pipeline(const std::string& pipeline_path, const std::string& out_dir,
                            int threads, bool quiet);

}  // namespace wovenform::pipelines
