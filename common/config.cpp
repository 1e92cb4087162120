#include "common/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <vector>

#include "common/errors.hpp"
#include "common/json_text.hpp"

namespace wovenform::common {

using nlohmann::json;

namespace {

/// One validation failure, before it becomes an InputError.
struct Failure {
  std::string pointer;
  std::string value;
  std::string expected;
};

/// Thrown inside the validator; carries a structured failure so oneOf/anyOf can choose among them.
struct ValidationFailure {
  Failure f;
};

std::string escape_token(const std::string& key) {
  std::string out;
  for (char ch : key) {
    if (ch == '~')
      out += "~0";
    else if (ch == '/')
      out += "~1";
    else
      out += ch;
  }
  return out;
}

std::size_t depth(const std::string& pointer) {
  return static_cast<std::size_t>(std::count(pointer.begin(), pointer.end(), '/'));
}

/// The value as JSON text, cut to a readable length.
std::string short_dump(const json& v) {
  std::string s = v.dump();
  constexpr std::size_t max_len = 60;
  if (s.size() > max_len) s = s.substr(0, max_len - 3) + "...";
  return s;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

std::string type_phrase(const std::string& t) {
  if (t == "number") return "a number";
  if (t == "integer") return "an integer";
  if (t == "string") return "a string";
  if (t == "object") return "an object";
  if (t == "array") return "an array";
  if (t == "boolean") return "a boolean";
  if (t == "null") return "null";
  throw std::logic_error("schema: unknown type \"" + t + "\"");
}

bool has_type(const json& v, const std::string& t) {
  if (t == "number") return v.is_number();
  if (t == "integer") {
    if (v.is_number_integer()) return true;
    if (v.is_number_float()) {
      const double d = v.get<double>();
      return std::isfinite(d) && std::floor(d) == d;
    }
    return false;
  }
  if (t == "string") return v.is_string();
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "boolean") return v.is_boolean();
  if (t == "null") return v.is_null();
  throw std::logic_error("schema: unknown type \"" + t + "\"");
}

/// Edit distance, for "did you mean" on unknown keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

const std::set<std::string>& known_keywords() {
  static const std::set<std::string> k{
      "type", "properties", "required", "additionalProperties", "minimum", "maximum",
      "exclusiveMinimum", "exclusiveMaximum", "enum", "const", "items", "minItems", "maxItems",
      "minLength", "maxLength", "default", "oneOf", "anyOf", "$ref",
      // annotations, ignored
      "description", "title", "$schema", "$id", "$comment", "examples", "units", "definitions"};
  return k;
}

class Validator {
 public:
  explicit Validator(const json& root) : root_(root) {}

  /// Validates `v` (at `ptr`) against `schema`, injecting defaults into `v`.
  void check(json& v, const json& schema_in, const std::string& ptr) const {
    const json& schema = resolve(schema_in);
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) fail(ptr, short_dump(v), "nothing here (not allowed by the schema)");
      return;
    }
    if (!schema.is_object())
      throw std::logic_error("schema: a schema must be an object or boolean");
    for (auto it = schema.begin(); it != schema.end(); ++it)
      if (!known_keywords().count(it.key()))
        throw std::logic_error("schema: unsupported keyword \"" + it.key() + "\" (used for " +
                               (ptr.empty() ? "/" : ptr) + ")");

    if (schema.contains("oneOf")) check_alternatives(v, schema["oneOf"], ptr, true);
    if (schema.contains("anyOf")) check_alternatives(v, schema["anyOf"], ptr, false);
    if (schema.contains("type")) check_type(v, schema["type"], ptr);
    if (schema.contains("const") && v != schema["const"])
      fail(ptr, short_dump(v), "the value " + short_dump(schema["const"]));
    if (schema.contains("enum")) check_enum(v, schema["enum"], ptr);
    if (v.is_number()) check_range(v.get<double>(), schema, ptr, short_dump(v));
    if (v.is_string()) check_length(v.get<std::string>(), schema, ptr);
    if (v.is_array()) check_array(v, schema, ptr);
    if (v.is_object()) check_object(v, schema, ptr);
  }

 private:
  [[noreturn]] static void fail(const std::string& ptr, const std::string& value,
                                const std::string& expected) {
    throw ValidationFailure{{ptr, value, expected}};
  }

  /// Follows $ref chains ("#/a/b" pointers into the root schema).
  const json& resolve(const json& schema) const {
    const json* s = &schema;
    for (int hops = 0; s->is_object() && s->contains("$ref"); ++hops) {
      if (hops > 64) throw std::logic_error("schema: $ref chain too long (a cycle?)");
      const json& ref = (*s)["$ref"];
      if (!ref.is_string() || ref.get<std::string>().rfind("#", 0) != 0)
        throw std::logic_error("schema: $ref " + ref.dump() + ", expected \"#/definitions/NAME\"");
      const std::string p = ref.get<std::string>().substr(1);
      try {
        s = &root_.at(json::json_pointer(p));
      } catch (const json::exception&) {
        throw std::logic_error("schema: $ref " + ref.dump() + " does not resolve");
      }
    }
    return *s;
  }

  static void check_type(const json& v, const json& type, const std::string& ptr) {
    std::vector<std::string> types;
    if (type.is_string())
      types.push_back(type.get<std::string>());
    else if (type.is_array())
      for (const auto& t : type) types.push_back(t.get<std::string>());
    else
      throw std::logic_error("schema: \"type\" must be a string or an array");
    std::vector<std::string> phrases;
    for (const auto& t : types) {
      if (has_type(v, t)) return;
      phrases.push_back(type_phrase(t));
    }
    fail(ptr, short_dump(v), join(phrases, " or "));
  }

  static void check_enum(const json& v, const json& options, const std::string& ptr) {
    std::vector<std::string> names;
    for (const auto& o : options) {
      if (v == o) return;
      names.push_back(o.dump());
    }
    fail(ptr, short_dump(v), "one of: " + join(names, ", "));
  }

  static void check_range(double x, const json& s, const std::string& ptr, const std::string& val) {
    auto bound = [&](const char* key) { return s[key].get<double>(); };
    auto text = [&](const char* key) { return s[key].dump(); };
    if (s.contains("exclusiveMinimum") && !s["exclusiveMinimum"].is_number())
      throw std::logic_error("schema: exclusiveMinimum must be a number (draft-07 form)");
    if (s.contains("exclusiveMaximum") && !s["exclusiveMaximum"].is_number())
      throw std::logic_error("schema: exclusiveMaximum must be a number (draft-07 form)");
    const bool has_lo = s.contains("minimum"), has_hi = s.contains("maximum");
    const bool has_xlo = s.contains("exclusiveMinimum"), has_xhi = s.contains("exclusiveMaximum");
    std::vector<std::string> all;
    if (has_xlo) all.push_back("> " + text("exclusiveMinimum"));
    if (has_lo) all.push_back(">= " + text("minimum"));
    if (has_xhi) all.push_back("< " + text("exclusiveMaximum"));
    if (has_hi) all.push_back("<= " + text("maximum"));
    const std::string expected = "a number " + join(all, " and ");
    if ((has_xlo && !(x > bound("exclusiveMinimum"))) || (has_lo && !(x >= bound("minimum"))) ||
        (has_xhi && !(x < bound("exclusiveMaximum"))) || (has_hi && !(x <= bound("maximum"))))
      fail(ptr, val, expected);
  }

  static void check_length(const std::string& str, const json& s, const std::string& ptr) {
    if (s.contains("minLength") && str.size() < s["minLength"].get<std::size_t>())
      fail(ptr, short_dump(json(str)),
           "a string of at least " + s["minLength"].dump() + " characters");
    if (s.contains("maxLength") && str.size() > s["maxLength"].get<std::size_t>())
      fail(ptr, short_dump(json(str)),
           "a string of at most " + s["maxLength"].dump() + " characters");
  }

  void check_array(json& v, const json& s, const std::string& ptr) const {
    const std::string count = std::to_string(v.size()) + (v.size() == 1 ? " item" : " items");
    if (s.contains("minItems") && v.size() < s["minItems"].get<std::size_t>())
      fail(ptr, count, "at least " + s["minItems"].dump() + " items");
    if (s.contains("maxItems") && v.size() > s["maxItems"].get<std::size_t>())
      fail(ptr, count, "at most " + s["maxItems"].dump() + " items");
    if (s.contains("items")) {
      if (!s["items"].is_object() && !s["items"].is_boolean())
        throw std::logic_error("schema: only a single schema is supported for \"items\"");
      for (std::size_t i = 0; i < v.size(); ++i)
        check(v[i], s["items"], ptr + "/" + std::to_string(i));
    }
  }

  void check_object(json& v, const json& s, const std::string& ptr) const {
    static const json empty = json::object();
    const json& props = s.contains("properties") ? s["properties"] : empty;
    // Defaults first: a default is itself validated (and so gets its own nested defaults).
    for (auto it = props.begin(); it != props.end(); ++it) {
      if (v.contains(it.key())) continue;
      const json& ps = resolve(it.value());
      if (ps.is_object() && ps.contains("default")) v[it.key()] = ps["default"];
    }
    // Unknown keys first: a misspelt required key is best reported with "did you mean".
    const bool closed = s.contains("additionalProperties") &&
                        s["additionalProperties"].is_boolean() &&
                        !s["additionalProperties"].get<bool>();
    if (closed)
      for (auto it = v.begin(); it != v.end(); ++it)
        if (!props.contains(it.key()))
          fail(ptr + "/" + escape_token(it.key()), "an unknown key \"" + it.key() + "\"",
               known_keys(props, it.key()));
    if (s.contains("required"))
      for (const auto& r : s["required"]) {
        const std::string key = r.get<std::string>();
        if (!v.contains(key)) fail(ptr, "no \"" + key + "\"", "a required key \"" + key + "\"");
      }
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string child = ptr + "/" + escape_token(it.key());
      if (props.contains(it.key()))
        check(it.value(), props[it.key()], child);
      else if (s.contains("additionalProperties"))
        check(it.value(), s["additionalProperties"], child);
    }
  }

  static std::string known_keys(const json& props, const std::string& key) {
    std::vector<std::string> names;
    std::string best;
    std::size_t best_d = std::string::npos;
    for (auto it = props.begin(); it != props.end(); ++it) {
      names.push_back(it.key());
      const std::size_t d = edit_distance(key, it.key());
      if (d < best_d) best_d = d, best = it.key();
    }
    if (names.empty()) return "no keys here";
    std::string out = "one of: " + join(names, ", ");
    if (best_d <= std::max<std::size_t>(2, key.size() / 4))
      out += " (did you mean \"" + best + "\"?)";
    return out;
  }

  /// The `kind` constant of an alternative, if it declares one.
  const json* kind_of(const json& alt) const {
    const json& a = resolve(alt);
    if (!a.is_object() || !a.contains("properties")) return nullptr;
    const json& p = a["properties"];
    if (!p.contains("kind")) return nullptr;
    const json& k = resolve(p["kind"]);
    if (k.is_object() && k.contains("const")) return &k["const"];
    if (k.is_object() && k.contains("enum") && k["enum"].size() == 1) return &k["enum"][0];
    return nullptr;
  }

  void check_alternatives(json& v, const json& alts, const std::string& ptr,
                          bool exactly_one) const {
    if (!alts.is_array() || alts.empty())
      throw std::logic_error("schema: oneOf/anyOf must be a non-empty array");
    // Discriminated by "kind": validate against the matching branch only, report its error.
    std::vector<std::string> kinds;
    for (const auto& a : alts)
      if (const json* k = kind_of(a)) kinds.push_back(k->dump());
    if (v.is_object() && kinds.size() == alts.size()) {
      if (!v.contains("kind"))
        fail(ptr, "no \"kind\"", "a required key \"kind\" (one of: " + join(kinds, ", ") + ")");
      for (const auto& a : alts)
        if (*kind_of(a) == v["kind"]) {
          check(v, a, ptr);
          return;
        }
      fail(ptr + "/kind", short_dump(v["kind"]), "one of: " + join(kinds, ", "));
    }
    std::vector<Failure> failures;
    std::vector<json> matches;
    for (const auto& a : alts) {
      json trial = v;
      try {
        check(trial, a, ptr);
        matches.push_back(std::move(trial));
        if (!exactly_one) break;
      } catch (const ValidationFailure& e) {
        failures.push_back(e.f);
      }
    }
    if (matches.size() == 1) {
      v = std::move(matches.front());
      return;
    }
    if (matches.size() > 1)
      fail(ptr, short_dump(v),
           "a value matching exactly one alternative, but it matches " +
               std::to_string(matches.size()));
    // No match: the deepest failure is the most specific; equally deep ones are listed together.
    std::size_t deepest = 0;
    for (const auto& f : failures) deepest = std::max(deepest, depth(f.pointer));
    std::vector<std::string> expected;
    const Failure* first = nullptr;
    for (const auto& f : failures)
      if (depth(f.pointer) == deepest && (!first || f.pointer == first->pointer)) {
        if (!first) first = &f;
        if (std::find(expected.begin(), expected.end(), f.expected) == expected.end())
          expected.push_back(f.expected);
      }
    fail(first->pointer, first->value, join(expected, "; or "));
  }

  const json& root_;
};

/// The parser's message without its "last read: '...'" token, which for an unterminated string
/// is the whole rest of the file (a truncated weave was echoed in full).
std::string parser_message(const std::string& what) {
  std::string msg = what;
  const auto col = msg.find("column ");
  const auto colon = col == std::string::npos ? msg.find("] ") : msg.find(": ", col);
  if (colon != std::string::npos) msg = msg.substr(colon + 2);
  const std::string token = "; last read: '";
  const auto t = msg.find(token);
  if (t == std::string::npos) return msg;
  // The token ends at the last "'; expected" (the parser's own suffix) or at the last quote.
  const auto e = msg.rfind("'; expected ");
  const auto end = e != std::string::npos && e >= t + token.size() ? e + 1 : msg.rfind('\'');
  return msg.substr(0, t) +
         (end != std::string::npos && end + 1 < msg.size() ? msg.substr(end + 1) : "");
}

}  // namespace

json parse_json_file(const std::string& path) {
  const std::string text = read_json_text(path);
  check_json_limits(text, path);  // before the parser and every recursive pass after it
  // Duplicate keys would silently keep the last value: reject them, naming the JSON pointer.
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames;
  auto pointer = [&frames] {
    std::string p;
    for (std::size_t i = 0; i + 1 < frames.size(); ++i)
      p += "/" + (frames[i].array ? std::to_string(frames[i].index) : escape_token(frames[i].key));
    return p;
  };
  const json::parser_callback_t on_event = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames.emplace_back();
        break;
      case json::parse_event_t::array_start:
        frames.emplace_back();
        frames.back().array = true;
        break;
      case json::parse_event_t::key: {
        const std::string k = parsed.get<std::string>();
        if (!frames.back().keys.insert(k).second)
          throw InputError(path, pointer() + "/" + escape_token(k), "\"" + k + "\" a second time",
                           "each key once per object");
        frames.back().key = k;
        break;
      }
      case json::parse_event_t::value:
        if (!frames.empty() && frames.back().array) ++frames.back().index;
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames.pop_back();
        if (!frames.empty() && frames.back().array) ++frames.back().index;
        break;
    }
    return true;
  };
  try {
    return json::parse(text, on_event);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based: the byte where the parser stopped.
    const std::size_t stop = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const TextPlace p = place_of(text, stop);
    throw InputError(path + ": line " + std::to_string(p.line) + ", column " +
                     std::to_string(p.column) + ": " + parser_message(e.what()) + "; " +
                     excerpt_at(text, stop));
  } catch (const json::exception& e) {
    // A number beyond the range of a double ("number overflow parsing '1e400'"): the parser
    // gives no position, the number's first occurrence is the place.
    std::string msg = parser_message(e.what());
    const auto q = msg.find('\''), q2 = q == std::string::npos ? q : msg.find('\'', q + 1);
    const std::size_t at =
        q2 == std::string::npos ? std::string::npos : text.find(msg.substr(q + 1, q2 - q - 1));
    if (at == std::string::npos) throw InputError(path + ": " + msg + ", expected valid JSON");
    const TextPlace p = place_of(text, at);
    throw InputError(path + ": line " + std::to_string(p.line) + ", column " +
                     std::to_string(p.column) + ": " + msg +
                     ", expected a number within the range of a double; " + excerpt_at(text, at));
  }
}

json validate(const json& doc, const json& schema, const std::string& file) {
  json out = doc;
  try {
    Validator(schema).check(out, schema, "");
  } catch (const ValidationFailure& e) {
    throw InputError(file, e.f.pointer, e.f.value, e.f.expected);
  }
  return out;
}

json load_validated(const std::string& path, const std::string& schema_path) {
  const json schema = parse_json_file(schema_path);
  const json doc = parse_json_file(path);
  return validate(doc, schema, path);
}

std::string data_dir() {
  const char* env = std::getenv("WOVENFORM_DATA_DIR");
  if (env && *env) return env;
  // An installed binary: its data where `cmake --install` put it beside the binary's directory;
  // a binary in the build tree has none there and takes the source tree's.
  static const std::string found = [] {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const auto d = (exe.parent_path() / WOVENFORM_DATA_FROM_BIN).lexically_normal();
      if (std::filesystem::is_directory(d / "schemas", ec)) return d.string();
    }
    return std::string(WOVENFORM_SOURCE_DIR "/data");
  }();
  return found;
}

std::string schema_dir() { return data_dir() + "/schemas"; }

}  // namespace wovenform::common
