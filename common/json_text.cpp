#include "common/json_text.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "common/errors.hpp"

namespace wovenform::common {

std::string read_json_text(const std::string& path) {
  struct stat st {};
  // The size first: a multi-gigabyte file given by mistake is refused without reading it.
  if (::stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw InputError(path + ": cannot open the file, expected a readable JSON file");
  auto too_large = [&](const std::string& size) {
    return InputError(path + ": " + size + " bytes, expected a JSON input of at most " +
                      std::to_string(json_max_bytes) + " bytes");
  };
  if (static_cast<std::size_t>(st.st_size) > json_max_bytes)
    throw too_large(std::to_string(st.st_size));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file, expected a readable JSON file");
  // Read to the limit and one byte past it: a pipe or a device (/dev/zero has size 0) that
  // never ends is refused instead of read for ever.
  std::string text;
  char buf[1 << 16];
  while (in && text.size() <= json_max_bytes) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  if (text.size() > json_max_bytes) throw too_large("more than " + std::to_string(json_max_bytes));
  if (in.bad()) throw InputError(path + ": read failed, expected a readable JSON file");
  return text;
}

TextPlace place_of(const std::string& text, std::size_t pos) {
  TextPlace p;
  const std::size_t stop = std::min(pos, text.size());
  for (std::size_t i = 0; i < stop; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

void check_json_limits(const std::string& text, const std::string& file) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > json_max_depth) {
        const TextPlace p = place_of(text, i);
        throw InputError(file + ": line " + std::to_string(p.line) + ", column " +
                         std::to_string(p.column) + ": nesting deeper than " +
                         std::to_string(json_max_depth) + " arrays/objects, expected at most " +
                         std::to_string(json_max_depth) + " levels (no input of wovenform " +
                         "nests more than 10)");
      }
    } else if (c == ']' || c == '}') {
      // Unbalanced closers are the parser's to report, with its own message.
      depth = std::max(depth - 1, 0);
    }
  }
}

std::string excerpt_at(const std::string& text, std::size_t pos) {
  constexpr std::size_t before = 40, after = 20;
  pos = std::min(pos, text.size());
  std::size_t a = pos, b = pos;
  while (a > 0 && pos - a < before && text[a - 1] != '\n') --a;
  while (b < text.size() && b - pos < after && text[b] != '\n') ++b;
  auto quoted = [&](std::size_t from, std::size_t to) {
    std::string out;
    for (std::size_t i = from; i < to; ++i) {
      const auto ch = static_cast<unsigned char>(text[i]);
      if (ch == '"' || ch == '\\') {
        out += '\\';
        out += static_cast<char>(ch);
      } else if (ch < 0x20 || ch >= 0x7f) {  // control and non-ASCII bytes, as escapes
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", ch);
        out += buf;
      } else {
        out += static_cast<char>(ch);
      }
    }
    return out;
  };
  std::string s = "near \"" + std::string(a > 0 && text[a - 1] != '\n' ? "..." : "") +
                  quoted(a, pos) + "\" <-- here";
  if (b > pos)
    s += ", then \"" + quoted(pos, b) + (b < text.size() && text[b] != '\n' ? "..." : "") + "\"";
  return s;
}

}  // namespace wovenform::common
