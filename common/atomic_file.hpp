#pragma once
/// "Nothing half-written is left looking finished": files are written under path + ".partial"
/// and renamed to their final name only when complete (rename is atomic within a directory).
/// Write failures throw std::runtime_error naming the file (exit code 1: not an input error).
#include <fstream>
#include <string>

namespace wovenform::common {

/// The temporary name used while `path` is being written.
std::string partial_path(const std::string& path);

/// Writes `content` to path+".partial" then renames to path.
void write_text_atomic(const std::string& path, const std::string& content);

/// Renames path+".partial" to path (for writers that fill the partial file themselves, e.g. HDF5).
void commit_partial(const std::string& path);

/// RAII: open a stream on path+".partial"; commit() renames; destructor without commit removes
/// the partial file.
class AtomicOfstream {
 public:
  explicit AtomicOfstream(const std::string& path);
  AtomicOfstream(const AtomicOfstream&) = delete;
  AtomicOfstream& operator=(const AtomicOfstream&) = delete;
  ~AtomicOfstream();

  std::ofstream& stream() { return out_; }
  /// Flushes, checks that every write succeeded, closes and renames. Call once.
  void commit();

 private:
  std::string path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace wovenform::common
