#include "pipelines/commands.hpp"

namespace wovenform::pipelines {

void add_output_option(CLI::App& cmd, std::string& dir) {
  CLI::Option* output =
      cmd.add_option("-o,--output", dir, "output directory")->capture_default_str();
  cmd.add_option("--out", dir, "the older name of --output")->group("")->excludes(output);
}

}  // namespace wovenform::pipelines
