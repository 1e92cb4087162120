// One run per output directory (issue 19): a second lock is refused with exit 2's InputError
// while the first is held, in this process or another, and a holder killed with SIGKILL leaves
// no stale lock.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>

#include "common/directory_lock.hpp"
#include "test_support.hpp"

using wovenform::common::DirectoryLock;
using wovenform::testing::message_of;

TEST(DirectoryLock, ASecondLockIsRefusedUntilTheFirstEnds) {
  wovenform::testing::TempDir d("wovenform_test_lock");
  const std::string out = d / "out";
  {
    const DirectoryLock first(out);
    EXPECT_TRUE(std::filesystem::is_directory(out));
    const std::string msg = message_of([&] { const DirectoryLock second(out); });
    EXPECT_EQ(msg.rfind(out + ": the output directory is in use by another wovenform run (pid " +
                            std::to_string(::getpid()) + ", since ",
                        0),
              0u)
        << msg;
    EXPECT_NE(msg.find("choose another -o"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(const DirectoryLock again(out));
}

TEST(DirectoryLock, AKilledHolderLeavesNoStaleLock) {
  wovenform::testing::TempDir d("wovenform_test_lock");
  const std::string out = d / "out";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // holds the lock until killed
    const DirectoryLock held(out);
    const char c = 1;
    if (::write(ready[1], &c, 1) != 1) ::_exit(1);
    for (;;) ::pause();
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  const std::string msg = message_of([&] { const DirectoryLock second(out); });
  EXPECT_NE(msg.find("pid " + std::to_string(child)), std::string::npos) << msg;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_NO_THROW(const DirectoryLock after(out));  // the kernel released it
  ::close(ready[0]);
  ::close(ready[1]);
}
