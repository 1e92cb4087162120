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
  /// "FILE: at POINTER: got VALUE, expected EXPECTED"; a pointer or value of more than 160
  /// characters (a key of 100 000 brackets, a string of 10 000) is cut in its middle.
  InputError(const std::string& file, const std::string& where, const std::string& value,
             const std::string& expected)
      : std::runtime_error(file + ": at " + (where.empty() ? std::string("/") : cut(where)) +
                           ": got " + cut(value) + ", expected " + cut(expected, 800)) {}

  /// s, or its start and end with " ... " between when longer than `max`.
  static std::string cut(const std::string& s, std::size_t max = 160) {
    if (s.size() <= max) return s;
    // at character boundaries: a UTF-8 sequence cut in two would make the text unprintable
    auto boundary = [&s](std::size_t i) {
      while (i > 0 && i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) --i;
      return i;
    };
    const std::size_t head = boundary(max / 2), tail = boundary(s.size() - max / 2 + 5);
    return s.substr(0, head) + " ... " + s.substr(tail);
  }
};

/// Numerical failure: what diverged, where, at what step.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wovenform::common
