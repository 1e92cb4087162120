#pragma once
/// The raw text of a JSON input, checked before any recursive code sees it.
///
/// nlohmann::json parses iteratively, but copying, dumping and schema validation recurse once per
/// nesting level: 100 000 nested brackets (as the whole file or under "description") overflowed
/// the stack of `wovenform form` (exit 139). Every JSON input (scenes, weaves, pipelines,
/// tables.json, summaries read back) is read through read_json_text and check_json_limits, from
/// parse_json_file (common/config.hpp), so the limits hold in one place.
#include <cstddef>
#include <string>

namespace wovenform::common {

/// Largest JSON input accepted [bytes]. The shipped files are below 40 kB; a JSON input of more
/// than this is not one of ours (a mesh or an HDF5 file given by mistake).
inline constexpr std::size_t json_max_bytes = 16u << 20;
/// Deepest nesting of arrays and objects accepted. The shipped files and schemas nest at most
/// 10 levels; 64 leaves room and keeps every recursive pass a few kB of stack.
inline constexpr int json_max_depth = 64;

/// The file's bytes; InputError "FILE: cannot open ..." when unreadable, "FILE: N bytes,
/// expected at most ..." when larger than json_max_bytes (checked on its size, before reading).
std::string read_json_text(const std::string& path);

/// InputError "FILE: line L, column C: nesting deeper than 64 arrays/objects ..." at the first
/// bracket past json_max_depth (brackets inside strings do not count). Linear, no recursion.
void check_json_limits(const std::string& text, const std::string& file);

/// 1-based line and column of byte `pos` of `text`.
struct TextPlace {
  std::size_t line = 1, column = 1;
};
TextPlace place_of(const std::string& text, std::size_t pos);

/// A short quote of the text around byte `pos` (at most ~40 characters before and 20 after, on
/// its line, control bytes shown as \xNN), with " <-- here" at the position: what a parse error
/// message shows instead of the whole rest of the file.
std::string excerpt_at(const std::string& text, std::size_t pos);

}  // namespace wovenform::common
