#pragma once
/// Mutations of input files for the fuzz test (test_input_fuzz.cpp): what a careless edit, a
/// truncated copy or a hostile file does to a JSON or CSV input. Deterministic: one seed gives
/// the same cases on every run (std::mt19937_64 and libstdc++'s distributions).
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace wovenform::test {

class InputMutator {
 public:
  explicit InputMutator(std::uint64_t seed) : rng_(seed) {}

  /// One to three mutations of `doc`, structural (on the parsed document) or textual (on its
  /// text); returns the file's new content and appends what was done to `what`.
  std::string mutate_json(const nlohmann::json& doc, std::string& what) {
    nlohmann::json d = doc;
    const int n = 1 + pick(3);
    bool as_text = false;
    std::string text;
    for (int i = 0; i < n; ++i) {
      if (!as_text && pick(3) > 0) {
        what += structural(d) + "; ";
      } else {
        if (!as_text) text = d.dump(pick(2) ? 2 : -1);
        as_text = true;
        what += textual(text) + "; ";
      }
    }
    return as_text ? text : d.dump(2);
  }

  /// One to three mutations of a CSV file: cells, rows, columns or its text.
  std::string mutate_csv(const std::string& csv, std::string& what) {
    std::string text = csv;
    const int n = 1 + pick(3);
    for (int i = 0; i < n; ++i) what += (pick(3) > 0 ? csv_edit(text) : textual(text)) + "; ";
    return text;
  }

  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

 private:
  /// Values of every JSON type, at and past the limits of what a reader may assume.
  nlohmann::json hostile_value() {
    using nlohmann::json;
    switch (pick(34)) {
      case 0:
        return nullptr;
      case 1:
        return true;
      case 2:
        return false;
      case 3:
        return 0;
      case 4:
        return -0.0;
      case 5:
        return 1;
      case 6:
        return -1;
      case 7:
        return 0.5;
      case 8:
        return 1e-300;
      case 9:
        return 5e-324;
      case 10:
        return -1e-300;
      case 11:
        return 1e300;
      case 12:
        return -1e300;
      case 13:
        return 1.7976931348623157e308;
      case 14:
        return 2147483648LL;
      case 15:
        return -2147483649LL;
      case 16:
        return 9223372036854775807LL;
      case 17:
        return std::numeric_limits<std::int64_t>::min();
      case 18:
        return 18446744073709551615ULL;
      case 19:
        return "";
      case 20:
        return "x";
      case 21:
        return "inf";
      case 22:
        return "NaN";
      case 23:
        return std::string(10000, 'a');
      case 24:
        return json::array();
      case 25:
        return json::object();
      case 26:
        return json::array({0});
      case 27:
        return json::array({1, 2, 3});
      case 28:
        return json::array({json::array()});
      case 29:
        return json::object({{"", 1}});
      case 30:
        return std::vector<int>(10000, 0);
      case 31:
        return 1e9;
      case 32:
        return 123456789;
      default:
        return "\xc3\xa9\xe2\x82\xac";  // é€: UTF-8 outside ASCII
    }
  }

  /// Every pointer in the document (containers too), the root as "".
  static void pointers(const nlohmann::json& j, const std::string& at,
                       std::vector<std::string>& out) {
    out.push_back(at);
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it)
        pointers(it.value(), at + "/" + escape(it.key()), out);
    else if (j.is_array())
      for (std::size_t i = 0; i < j.size(); ++i) pointers(j[i], at + "/" + std::to_string(i), out);
  }
  static std::string escape(const std::string& k) {
    std::string s;
    for (char c : k) s += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return s;
  }

  std::string structural(nlohmann::json& d) {
    using nlohmann::json;
    std::vector<std::string> ptrs;
    pointers(d, "", ptrs);
    const std::string p = ptrs[static_cast<std::size_t>(pick(static_cast<int>(ptrs.size())))];
    const json::json_pointer jp(p);
    json& v = d[jp];
    switch (pick(9)) {
      case 0: {  // delete it
        if (p.empty()) {
          d = json::object();
          return "root emptied";
        }
        json& parent = d[jp.parent_pointer()];
        const std::string last = jp.back();
        if (parent.is_object())
          parent.erase(last);
        else
          parent.erase(static_cast<std::size_t>(std::stoul(last)));
        return "deleted " + p;
      }
      case 1:
      case 2: {
        v = hostile_value();
        return "replaced " + p + " by " + v.dump().substr(0, 40);
      }
      case 3: {  // an unknown key, or a typo of a known one
        if (!v.is_object()) {
          v = hostile_value();
          return "replaced " + p + " by " + v.dump().substr(0, 40);
        }
        if (!v.empty() && pick(2)) {
          auto it = v.begin();
          std::advance(it, pick(static_cast<int>(v.size())));
          const std::string k = it.key();
          json moved = it.value();
          v.erase(k);
          v[k + "s"] = moved;
          return "renamed " + p + "/" + k + " to " + k + "s";
        }
        v["unexpected_key"] = hostile_value();
        return "added " + p + "/unexpected_key";
      }
      case 4: {  // scaled numbers
        if (!v.is_number()) {
          v = hostile_value();
          return "replaced " + p + " by " + v.dump().substr(0, 40);
        }
        static const double factors[] = {-1, 0, 1e-6, 1e6, 1e-300, 1e300, 1.0000001, 0.5, 2, 1e3};
        const double f = factors[pick(10)];
        v = v.get<double>() * f;
        return "scaled " + p + " by " + std::to_string(f);
      }
      case 5: {  // arrays: emptied, an item twice, many items
        if (!v.is_array()) {
          v = json::array({v});
          return "wrapped " + p + " in an array";
        }
        if (v.empty() || pick(3) == 0) {
          v = json::array();
          return "emptied " + p;
        }
        if (pick(2)) {
          v.push_back(v[0]);
          return "repeated " + p + "/0 at the end";
        }
        const json item = v[0];
        for (int i = 0; i < 2000; ++i) v.push_back(item);
        return "2000 more items in " + p;
      }
      case 6: {  // deep nesting, at and past the limit
        static const int depths[] = {63, 65, 1000, 100000};
        const int n = depths[pick(4)];
        json deep = 1;
        // built from the inside out: iterative, as any reader must be
        for (int i = 0; i < std::min(n, 200); ++i)
          deep = pick(2) ? json::array({deep}) : json{{"a", deep}};
        if (n > 200) {
          // past 200 levels the document itself cannot be dumped safely: marked, expanded as text
          v = "@@DEEP" + std::to_string(n) + "@@";
          return "nested " + std::to_string(n) + " levels at " + p;
        }
        v = deep;
        return "nested " + std::to_string(std::min(n, 200)) + " levels at " + p;
      }
      case 7: {  // a string where a number was, and the other way round
        if (v.is_number()) {
          v = v.dump();
          return "quoted " + p;
        }
        v = 3.14;
        return "replaced " + p + " by 3.14";
      }
      default: {  // a whole container replaced by a scalar or the other way round
        v = v.is_structured() ? json(42) : json::object({{"value", v}});
        return "changed the type of " + p;
      }
    }
  }

  std::string textual(std::string& t) {
    const auto at = [&](std::size_t n) {
      return std::uniform_int_distribution<std::size_t>(0, n)(rng_);
    };
    switch (pick(10)) {
      case 0: {
        const std::size_t n = t.empty() ? 0 : at(t.size() - 1);
        t.resize(n);
        return "truncated to " + std::to_string(n) + " bytes";
      }
      case 1: {  // random bytes over random places
        const int n = 1 + pick(8);
        for (int i = 0; i < n && !t.empty(); ++i)
          t[at(t.size() - 1)] = static_cast<char>(pick(256));
        return std::to_string(n) + " bytes replaced";
      }
      case 2: {
        std::string g;
        const int n = 1 + pick(64);
        for (int i = 0; i < n; ++i) g += static_cast<char>(pick(256));
        t.insert(at(t.size()), g);
        return std::to_string(n) + " garbage bytes inserted";
      }
      case 3: {
        if (t.empty()) return "nothing to delete";
        const std::size_t a = at(t.size() - 1), n = at(std::min<std::size_t>(200, t.size() - a));
        t.erase(a, n);
        return std::to_string(n) + " bytes deleted";
      }
      case 4: {
        if (t.empty()) return "nothing to repeat";
        const std::size_t a = at(t.size() - 1), n = at(std::min<std::size_t>(200, t.size() - a));
        t.insert(a, t.substr(a, n));
        return std::to_string(n) + " bytes repeated";
      }
      case 5: {
        static const char* wholes[] = {
            "",        "null",           "[]",           "{}",    "0",    "\"\"",
            "{\"a\":", "\xef\xbb\xbf{}", "\x00\x01\x02", "[1,2,", "{}{}", "nan"};
        const int k = pick(12);
        t = k == 8 ? std::string("\x00\x01\x02", 3) : std::string(wholes[k]);
        return "whole file replaced by " +
               nlohmann::json(t).dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
      }
      case 6: {  // brackets at a random place (unbalanced, or deep)
        const int n = pick(2) ? 1 + pick(10) : 100000;
        t.insert(at(t.size()), std::string(static_cast<std::size_t>(n), pick(2) ? '[' : '{'));
        return std::to_string(n) + " open brackets inserted";
      }
      case 7: {  // a NUL byte, or a BOM in front
        if (pick(2)) {
          t.insert(at(t.size()), std::string(1, '\0'));
          return "NUL byte inserted";
        }
        t = "\xef\xbb\xbf" + t;
        return "UTF-8 BOM in front";
      }
      case 8: {  // digits changed: numbers out of range, or not numbers
        static const char* repl[] = {"1e400", "-1e400", "1e-400",   "99999999999999999999",
                                     "0x10",  "+1",     ".5",       "1.",
                                     "-",     "1e",     "Infinity", "NaN"};
        std::vector<std::size_t> digits;
        for (std::size_t i = 0; i < t.size(); ++i)
          if (t[i] >= '0' && t[i] <= '9') digits.push_back(i);
        if (digits.empty()) return "no digits";
        const std::size_t i = digits[at(digits.size() - 1)];
        const char* r = repl[pick(12)];
        t.replace(i, 1, r);
        return std::string("a digit replaced by ") + r;
      }
      default: {  // quotes and escapes broken
        static const char* bits[] = {"\"", "\\", "\\u", "\\ud800", "\n", "\t", ",", ":"};
        const char* b = bits[pick(8)];
        t.insert(at(t.size()), b);
        return std::string("inserted ") + nlohmann::json(std::string(b)).dump();
      }
    }
  }

  std::string csv_edit(std::string& t) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= t.size(); ++i)
      if (i == t.size() || t[i] == '\n') {
        lines.push_back(t.substr(start, i - start));
        start = i + 1;
      }
    if (lines.empty()) lines.push_back("");
    const std::size_t li = static_cast<std::size_t>(pick(static_cast<int>(lines.size())));
    std::string what;
    switch (pick(6)) {
      case 0: {  // a cell replaced
        static const char* cells[] = {"nan", "NaN", "inf", "-inf",  "-1",    "1e308", "1e-320",
                                      "",    "abc", "1,2", "0x1p3", "1e400", "-0",    " 5 "};
        std::vector<std::string> f;
        std::size_t s = 0;
        std::string& l = lines[li];
        for (std::size_t i = 0; i <= l.size(); ++i)
          if (i == l.size() || l[i] == ',') {
            f.push_back(l.substr(s, i - s));
            s = i + 1;
          }
        const std::size_t fi = static_cast<std::size_t>(pick(static_cast<int>(f.size())));
        const char* c = cells[pick(14)];
        f[fi] = c;
        l.clear();
        for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
        what = "line " + std::to_string(li + 1) + " cell " + std::to_string(fi + 1) + " = \"" + c +
               "\"";
        break;
      }
      case 1:
        lines.erase(lines.begin() + static_cast<long>(li));
        what = "line " + std::to_string(li + 1) + " deleted";
        break;
      case 2:
        lines.insert(lines.begin() + static_cast<long>(li), lines[li]);
        what = "line " + std::to_string(li + 1) + " twice";
        break;
      case 3:
        lines[li] += ",7";
        what = "a column more on line " + std::to_string(li + 1);
        break;
      case 4:
        if (li + 1 < lines.size()) std::swap(lines[li], lines[li + 1]);
        what = "lines " + std::to_string(li + 1) + " and " + std::to_string(li + 2) + " swapped";
        break;
      default:
        lines[0] = pick(2) ? "" : lines[0] + "_renamed";
        what = "header changed";
        break;
    }
    t.clear();
    for (std::size_t i = 0; i < lines.size(); ++i) t += (i ? "\n" : "") + lines[i];
    return what;
  }

  std::mt19937_64 rng_;
};

/// Expands the "@@DEEPn@@" marks of structural() into n nested brackets (as text: a document
/// that deep cannot be built and dumped by a recursive writer).
inline std::string expand_deep_marks(std::string t) {
  for (std::size_t at; (at = t.find("\"@@DEEP")) != std::string::npos;) {
    const std::size_t end = t.find("@@\"", at + 7);
    const std::string digits = end == std::string::npos ? "" : t.substr(at + 7, end - at - 7);
    if (digits.empty() || digits.size() > 6 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      break;  // a mark cut by a later mutation: left as it is
    const int n = std::stoi(digits);
    t.replace(at, end + 3 - at,
              std::string(static_cast<std::size_t>(n), '[') + "1" +
                  std::string(static_cast<std::size_t>(n), ']'));
  }
  return t;
}

}  // namespace wovenform::test
