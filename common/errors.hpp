#pragma once
/// Error kinds of wovenform and the exit codes the command maps them to
/// (ARCHITECTURE.md): 2 bad input, 3 numerical failure, 1 anything else.
#include <stdexcept>
#include <string>

namespace wovenform::common {

inline constexpr int exit_ok = 0;
inline constexpr int exit_other = 1;
inline constexpr int exit_bad_input = 2;
inline constexpr int exit_numerical = 3;

/// Bad input: the message names the file, the JSON pointer or line, the value and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  /// "FILE: at POINTER: got VALUE, expected EXPECTED"
  InputError(const std::string& file, const std::string& where, const std::string& value,
             const std::string& expected)
      : std::runtime_error(file + ": at " + (where.empty() ? std::string("/") : where) + ": got " +
                           value + ", expected " + expected) {}
};

/// Numerical failure: what diverged, where, at what step.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wovenform::common
