#include "pipelines/commands.hpp"

namespace wovenform::pipelines {
void add_form_command(CLI::App& app, const GlobalOptions& global) {
  app.add_subcommand("form", "macro forming of a scene (SCENE.json)");
}
}  // namespace wovenform::pipelines
