/// Every test process gets a temp dir of its own: TMPDIR is pointed at a fresh folder under the
/// system temp dir before any test runs, and the folder is removed at exit. Tests name their
/// scratch files under std::filesystem::temp_directory_path() (which reads TMPDIR), so tests run
/// at once (ctest -j) never share a scratch folder, whatever name a test gives it.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace {

struct PrivateTmpdir {
  std::filesystem::path dir;
  PrivateTmpdir() {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) return;
    // Short: Open MPI puts its session sockets under TMPDIR, and a socket path has 107 bytes.
    dir = base / ("wft_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir, ec);
    if (!std::filesystem::create_directories(dir, ec) || ec) {
      dir.clear();
      return;
    }
    ::setenv("TMPDIR", dir.c_str(), 1);
  }
  ~PrivateTmpdir() {
    if (dir.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

const PrivateTmpdir private_tmpdir;

}  // namespace
