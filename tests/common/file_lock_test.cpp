#include "common/file_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

namespace hrssm {
namespace {

namespace fs = std::filesystem;

TEST(FileLock, ExcludesOtherProcessesAndNamesTheHolder) {
  const fs::path path = fs::temp_directory_path() / ("hrssm_lock_" + std::to_string(::getpid()));
  fs::remove(path);
  EXPECT_FALSE(file_is_locked(path.string()));
  {
    auto lock = FileLock::try_acquire(path.string());
    ASSERT_TRUE(lock);
    EXPECT_EQ(lock_holder_pid(path.string()), ::getpid());
    // flock excludes other open file descriptions, so a child process is refused.
    const pid_t child = ::fork();
    if (child == 0) _exit(FileLock::try_acquire(path.string()) ? 0 : 7);
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_EQ(WEXITSTATUS(status), 7);
    EXPECT_TRUE(file_is_locked(path.string()));
  }
  EXPECT_FALSE(file_is_locked(path.string()));
  EXPECT_TRUE(FileLock::try_acquire(path.string()));
  fs::remove(path);
}

}  // namespace
}  // namespace hrssm
