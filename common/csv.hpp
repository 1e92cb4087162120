#pragma once
/// Plain CSV: a header line of column names, then one line per row, comma separated.
#include <memory>
#include <string>
#include <vector>

namespace wovenform::common {

class AtomicOfstream;

/// Writes numbers row by row to path+".partial"; commit() renames it to `path`. Without commit
/// (e.g. an exception unwinds) the partial file is removed.
class CsvWriter {
 public:
  /// `digits`: significant digits (%.<digits>g); 10 by default, 17 round-trips a double exactly.
  CsvWriter(const std::string& path, std::vector<std::string> columns, int digits = 10);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();
  /// One row; throws std::invalid_argument unless it has one value per column.
  void row(const std::vector<double>& values);
  void commit();

 private:
  std::string path_;
  std::size_t n_columns_;
  int digits_;
  std::unique_ptr<AtomicOfstream> out_;
};

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  ///< rows[r] is file line r + 2
};

/// Reads a CSV file (fields may be double-quoted, "" inside quotes is a quote; CRLF is accepted;
/// trailing blank lines are ignored). InputError naming the file and the line on a missing file,
/// an empty file or a row whose field count differs from the header's.
CsvTable read_csv(const std::string& path);

/// The column `name` as finite numbers; InputError naming `file`, the line and the text otherwise.
std::vector<double> column_as_double(const CsvTable& table, const std::string& name,
                                     const std::string& file);

}  // namespace wovenform::common
