#pragma once
/// One run per output directory at a time. Two runs writing the same files would interleave
/// their outputs (and, for `meso`, their finished load cases) without either noticing.
///
/// The lock is flock(2) on DIR/.wovenform.lock: the kernel releases it when the holder's last
/// descriptor closes, also when the process is killed (SIGKILL, a power cut ends every process
/// anyway), so a killed run never leaves a stale lock; the file itself stays and is harmless.
#include <string>

namespace wovenform::common {

class DirectoryLock {
 public:
  /// Creates `dir` if needed and takes its lock without waiting. InputError "DIR: in use by
  /// another wovenform run (pid P, since T) ..." when another process (or another DirectoryLock
  /// in this one) holds it: exit 2, the directory is the input that is wrong.
  explicit DirectoryLock(const std::string& dir);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  ~DirectoryLock();

  /// DIR/.wovenform.lock
  static std::string lock_path(const std::string& dir);

 private:
  int fd_ = -1;
};

}  // namespace wovenform::common
