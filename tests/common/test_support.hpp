#pragma once
/// Helpers shared by the tests of common/: a scratch directory of the test's own (named after the
/// test and the process, so tests run in parallel do not share it) and the message of an InputError.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "common/errors.hpp"

namespace wovenform::testing {

struct TempDir {
  std::filesystem::path dir;
  explicit TempDir(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = std::filesystem::temp_directory_path() /
          (prefix + "_" + (info ? std::string(info->name()) : "x") + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~TempDir() { std::filesystem::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

/// The message of the InputError f throws; a test failure if it throws none.
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const common::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

}  // namespace wovenform::testing
