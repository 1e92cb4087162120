#pragma once
/// `wovenform run PIPELINE.json [-o DIR]`: weave -> tables -> forming scene -> comparison, one
/// progress line per stage. Tables are cached under <cache_dir>/<hash of the weave input>/ (the
/// hash of meso_input_hash), so a second run reuses them. Writes DIR/meso (or a link to the
/// cache in summary.json), DIR/scene.json (the scene with the computed tables), DIR/form/,
/// DIR/compare/ and DIR/summary.json.
#include <nlohmann/json.hpp>
#include <string>

namespace wovenform::pipelines {

nlohmann::json run_pipeline(const std::string& pipeline_path, const std::string& out_dir,
                            int threads, bool quiet);

}  // namespace wovenform::pipelines
