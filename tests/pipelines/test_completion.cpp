/// `wovenform completion bash`: the script is valid bash and completes what the command line
/// defines (subcommands, their flags, a flag's choices), as bash would call it.
#include <gtest/gtest.h>

#include <fstream>

#include "command_run.hpp"

namespace {
using wovenform::test::run_wovenform;
using wovenform::test::scratch_dir;

/// COMPREPLY for the words typed so far (the last one being completed).
std::string complete(const std::string& script, const std::string& words, const std::string& dir) {
  std::ofstream(dir + "/ask.sh") << "source " << script << "\nread -ra COMP_WORDS <<< \"" << words
                                 << "\"\n[[ \"" << words << "\" == *' ' ]] && COMP_WORDS+=('')\n"
                                 << "COMP_CWORD=$((${#COMP_WORDS[@]}-1))\n_wovenform\n"
                                 << "echo \"${COMPREPLY[*]}\"\n";
  const std::string out = dir + "/reply.txt";
  EXPECT_EQ(std::system(("bash " + dir + "/ask.sh > " + out).c_str()), 0) << words;
  std::string reply = wovenform::test::read_file(out);
  if (!reply.empty() && reply.back() == '\n') reply.pop_back();
  return reply;
}
}  // namespace

TEST(Completion, BashCompletesSubcommandsFlagsAndChoices) {
  const std::string dir = scratch_dir("completion", "bash");
  const auto r = run_wovenform("completion bash", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = dir + "/wovenform.bash";
  std::ofstream(script) << r.out;
  ASSERT_EQ(std::system(("bash -n " + script).c_str()), 0) << r.out;
  EXPECT_EQ(complete(script, "wovenform me", dir), "mesh meso");
  EXPECT_EQ(complete(script, "wovenform meso --de", dir), "--density");
  EXPECT_EQ(complete(script, "wovenform meso --density c", dir), "coarse");
  EXPECT_EQ(complete(script, "wovenform identify --opt", dir), "--optimizer");
  EXPECT_EQ(complete(script, "wovenform identify --optimizer ", dir), "lm bobyqa");
  EXPECT_EQ(complete(script, "wovenform --qu", dir), "--quiet");
  // every subcommand of the help is offered
  const auto help = run_wovenform("--help", dir);
  const std::string all = complete(script, "wovenform ", dir);
  for (const char* sub : {"form", "mesh", "compare", "meso", "run", "drape", "identify", "check"}) {
    EXPECT_NE(help.out.find(std::string("  ") + sub + " "), std::string::npos) << sub;
    EXPECT_NE((" " + all + " ").find(std::string(" ") + sub + " "), std::string::npos) << sub;
  }
  EXPECT_NE(run_wovenform("completion zsh", dir).code, 0);
}
