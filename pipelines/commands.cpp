#include "pipelines/commands.hpp"

namespace wovenform::pipelines {

void add_output_option(CLI::App& cmd, std::string& dir) {
  CLI::Option* output =
      cmd.add_option("-o,--output", dir, "output directory")->capture_default_str();
  CLI::Option* old = cmd.add_option("--out", dir, "the older name of --output")->group("");
  // Both at once are refused; checked after parsing rather than with Option::excludes, whose
  // note in the help ("Excludes: ") would name the hidden option by nothing.
  cmd.parse_complete_callback([output, old] {
    if (output->count() > 0 && old->count() > 0) throw CLI::ExcludesError("--out", "--output");
  });
}

}  // namespace wovenform::pipelines
