#include "common/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace wovenform::common {

std::string partial_path(const std::string& path) { return path + ".partial"; }

void commit_partial(const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(partial_path(path), path, ec);
  if (ec)
    throw std::runtime_error(path + ": cannot rename " + partial_path(path) +
                             " to it: " + ec.message());
}

void write_text_atomic(const std::string& path, const std::string& content) {
  AtomicOfstream f(path);
  f.stream() << content;
  f.commit();
}

AtomicOfstream::AtomicOfstream(const std::string& path)
    : path_(path), out_(partial_path(path), std::ios::binary | std::ios::trunc) {
  if (!out_)
    throw std::runtime_error(partial_path(path) +
                             ": cannot open for writing: " + std::strerror(errno));
}

void AtomicOfstream::commit() {
  if (committed_) throw std::logic_error(path_ + ": AtomicOfstream committed twice");
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
    std::error_code ec;
    std::filesystem::remove(partial_path(path_), ec);
    throw std::runtime_error(partial_path(path_) + ": write failed (disk full?)");
  }
  commit_partial(path_);
  committed_ = true;
}

AtomicOfstream::~AtomicOfstream() {
  if (committed_) return;
  out_.close();
  std::error_code ec;  // a destructor must not throw
  std::filesystem::remove(partial_path(path_), ec);
}

}  // namespace wovenform::common
