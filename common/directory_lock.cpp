#include "common/directory_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "common/errors.hpp"

namespace wovenform::common {

std::string DirectoryLock::lock_path(const std::string& dir) {
  return (std::filesystem::path(dir) / ".wovenform.lock").string();
}

DirectoryLock::DirectoryLock(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(dir + ": cannot create the output directory (" + ec.message() +
                     "), expected a writable place");
  const std::string path = lock_path(dir);
  // O_CLOEXEC: a child started by the run (none today) must not keep the lock after it.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(path + ": cannot open the output directory's lock file (" +
                     std::strerror(errno) + "), expected a writable directory");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    // Who holds it: the holder wrote its pid and start time into the file.
    char buf[128] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw InputError(dir + ": the output directory is in use by another wovenform run" +
                       (holder.empty() ? "" : " (" + holder + ")") +
                       ", expected a directory no other run writes: wait for it to end or " +
                       "choose another -o");
    throw InputError(path + ": cannot lock (" + std::strerror(err) +
                     "), expected a local directory that supports flock");
  }
  // Ours: say who holds it, for the message of a second run.
  char text[96];
  const std::time_t t = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  const int len =
      std::snprintf(text, sizeof text, "pid %ld, since %s\n", static_cast<long>(::getpid()), when);
  if (::ftruncate(fd_, 0) == 0 && len > 0) {
    const ssize_t w = ::pwrite(fd_, text, static_cast<std::size_t>(len), 0);
    (void)w;  // the text is only for the message; the lock is what matters
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace wovenform::common
