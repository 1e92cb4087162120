#include "common/csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/errors.hpp"

namespace wovenform::common {

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns, int digits)
    : path_(path),
      n_columns_(columns.size()),
      digits_(digits),
      out_(std::make_unique<AtomicOfstream>(path)) {
  if (columns.empty()) throw std::invalid_argument(path + ": a CSV file needs at least one column");
  if (digits < 1 || digits > 17) throw std::invalid_argument(path + ": digits must be in 1..17");
  auto& s = out_->stream();
  for (std::size_t i = 0; i < columns.size(); ++i) s << (i ? "," : "") << columns[i];
  s << '\n';
}

CsvWriter::~CsvWriter() = default;

void CsvWriter::row(const std::vector<double>& values) {
  if (!out_) throw std::logic_error(path_ + ": row after commit");
  if (values.size() != n_columns_)
    throw std::invalid_argument(path_ + ": row of " + std::to_string(values.size()) +
                                " values, expected " + std::to_string(n_columns_));
  auto& s = out_->stream();
  char buf[40];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.*g", digits_, values[i]);
    if (i) s << ',';
    s << buf;
  }
  s << '\n';
}

void CsvWriter::commit() {
  if (!out_) throw std::logic_error(path_ + ": committed twice");
  out_->commit();
  out_.reset();
}

namespace {
/// Splits one line into fields; `line_no` only for messages.
std::vector<std::string> split_fields(const std::string& line, const std::string& path,
                                      std::size_t line_no) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        fields.back() += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  if (quoted)
    throw InputError(path, "line " + std::to_string(line_no), "an unclosed quote",
                     "a closing \" on the same line");
  return fields;
}
}  // namespace

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file, expected a readable CSV file");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty())
    throw InputError(path, "line 1", "an empty file", "a header line of column names");
  CsvTable t;
  t.columns = split_fields(lines[0], path, 1);
  for (auto& c : t.columns) {
    const auto b = c.find_first_not_of(" \t"), e = c.find_last_not_of(" \t");
    c = b == std::string::npos ? "" : c.substr(b, e - b + 1);
  }
  for (std::size_t k = 1; k < lines.size(); ++k) {
    auto fields = split_fields(lines[k], path, k + 1);
    if (fields.size() != t.columns.size())
      throw InputError(path, "line " + std::to_string(k + 1),
                       std::to_string(fields.size()) + " fields",
                       std::to_string(t.columns.size()) + " fields, one per header column");
    t.rows.push_back(std::move(fields));
  }
  return t;
}

std::vector<double> column_as_double(const CsvTable& table, const std::string& name,
                                     const std::string& file) {
  std::size_t c = 0;
  while (c < table.columns.size() && table.columns[c] != name) ++c;
  if (c == table.columns.size()) {
    std::string known;
    for (std::size_t i = 0; i < table.columns.size(); ++i)
      known += (i ? ", " : "") + table.columns[i];
    throw InputError(file, "line 1", "no column \"" + name + "\"",
                     "a column \"" + name + "\" (the header has: " + known + ")");
  }
  std::vector<double> out;
  out.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::string& s = table.rows[r][c];
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(v))
      throw InputError(file, "line " + std::to_string(r + 2) + ", column " + name, "\"" + s + "\"",
                       "a finite number");
    out.push_back(v);
  }
  return out;
}

}  // namespace wovenform::common
