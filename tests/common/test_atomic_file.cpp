#include <gtest/gtest.h>

#include "test_support.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/atomic_file.hpp"

using namespace wovenform::common;
using wovenform::testing::TempDir;
using wovenform::testing::message_of;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(AtomicFile, WriteTextAtomicReplacesAndLeavesNoPartial) {
  TempDir t("wovenform_test_atomic");
  const std::string p = t / "a.txt";
  std::ofstream(p) << "old";
  write_text_atomic(p, "new content\n");
  EXPECT_EQ(slurp(p), "new content\n");
  EXPECT_FALSE(fs::exists(p + ".partial"));
}

TEST(AtomicFile, StreamAppearsOnlyOnCommit) {
  TempDir t("wovenform_test_atomic");
  const std::string p = t / "b.csv";
  {
    AtomicOfstream f(p);
    f.stream() << "x,y\n1,2\n";
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(fs::exists(p + ".partial"));
    f.commit();
    EXPECT_THROW(f.commit(), std::logic_error);
  }
  EXPECT_EQ(slurp(p), "x,y\n1,2\n");
  EXPECT_FALSE(fs::exists(p + ".partial"));
}

TEST(AtomicFile, AbandonedStreamRemovesPartialAndKeepsOldFile) {
  TempDir t("wovenform_test_atomic");
  const std::string p = t / "c.txt";
  std::ofstream(p) << "finished before";
  try {
    AtomicOfstream f(p);
    f.stream() << "half";
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(p + ".partial"));
  EXPECT_EQ(slurp(p), "finished before");
}

TEST(AtomicFile, UnwritableDirectoryThrows) {
  EXPECT_THROW(write_text_atomic("/nonexistent_dir_wovenform/x.txt", "x"), std::runtime_error);
}
