#pragma once
/// Runs the `wovenform` binary (WOVENFORM_BINARY) as a user does, for the command-line tests.
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "scratch_files.hpp"

namespace wovenform::test {

struct CommandResult {
  int code;         ///< exit code (-1 when killed by a signal)
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// `wovenform ARGS`, its stdout and stderr kept in `dir` (run.out, run.err).
inline CommandResult run_wovenform(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/run.out", err = dir + "/run.err";
  const int s =
      std::system((std::string(WOVENFORM_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
  return {WIFEXITED(s) ? WEXITSTATUS(s) : -1, read_file(out), read_file(err)};
}

}  // namespace wovenform::test
