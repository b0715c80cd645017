#include "common/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "support/scratch_files.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;

using test_support::fresh_dir;
using test_support::read_all;

TEST(AtomicFile, TheTemporaryIsHiddenBesideTheTargetAndKeepsTheExtension) {
  const std::string temp = temp_path_for("/data/run/episode_3.mp4");
  EXPECT_EQ(temp, "/data/run/.episode_3.part-" + std::to_string(::getpid()) + ".mp4");
  EXPECT_TRUE(is_temp_file_name(fs::path(temp).filename().string()));
  EXPECT_FALSE(is_temp_file_name("episode_3.mp4"));
  EXPECT_FALSE(is_temp_file_name(".hidden.mp4"));
}

TEST(AtomicFile, RemoveTempFilesDeletesOnlyTemporariesOfThatFolder) {
  const fs::path dir = fresh_dir("hrssm_atomic_cleanup");
  fs::create_directories(dir / "sub");
  for (const char* name : {".checkpoint.part-12.pt", "checkpoint.pt", ".hidden", "sub/.chunk_0.part-3.bin"})
    std::ofstream(dir / name) << "x";
  EXPECT_EQ(find_temp_files(dir.string(), /*recursive=*/true).size(), 2u);
  const auto removed = remove_temp_files(dir.string());
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(fs::path(removed[0]).filename(), ".checkpoint.part-12.pt");
  EXPECT_TRUE(fs::exists(dir / "checkpoint.pt"));
  EXPECT_TRUE(fs::exists(dir / ".hidden"));
  EXPECT_TRUE(fs::exists(dir / "sub/.chunk_0.part-3.bin"));  // not recursive
  EXPECT_TRUE(find_temp_files((dir / "missing").string(), true).empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, AtomicWriteReplacesContent) {
  const fs::path dir = fresh_dir("hrssm_atomic_replace");
  const fs::path file = dir / "state.txt";
  atomic_write_text(file.string(), "old");
  EXPECT_EQ(read_all(file), "old");
  atomic_write_text(file.string(), "new content");
  EXPECT_EQ(read_all(file), "new content");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), {}), 1);  // no temporary left
}

TEST(AtomicFile, FailedWriteLeavesOldFileIntact) {
  const fs::path dir = fresh_dir("hrssm_atomic_throw");
  const fs::path file = dir / "latest.pt";
  atomic_write_text(file.string(), "the good checkpoint");
  EXPECT_THROW(atomic_write(file.string(),
                            [](std::ostream& out) {
                              out << std::string(1 << 20, 'x');  // a partial, large write
                              throw std::runtime_error("crash in the middle");
                            }),
               std::runtime_error);
  EXPECT_EQ(read_all(file), "the good checkpoint");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), {}), 1);  // the partial temporary is gone
}

// A write past RLIMIT_FSIZE fails with EFBIG, as a full disk fails with ENOSPC.
TEST(AtomicFile, AWriteTheSystemRefusesIsAnIoErrorAndKeepsTheOldFile) {
  const fs::path dir = fresh_dir("hrssm_atomic_full");
  const fs::path file = dir / "state.bin";
  atomic_write_text(file.string(), "the good state");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* const old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool io_error = false;
  std::string message;
  try {
    atomic_write(file.string(), [](std::ostream& out) { out << std::string(1 << 16, 'x'); });
  } catch (const IoError& e) {
    io_error = true;
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(io_error);
  EXPECT_NE(message.find("cannot write '" + file.string() + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("disk full?"), std::string::npos) << message;
  EXPECT_EQ(read_all(file), "the good state");
  EXPECT_TRUE(find_temp_files(dir.string(), false).empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, ErrorsOfTheUsersPathAreUsageErrors) {
  EXPECT_THROW(throw_write_error("cannot create 'x'", EACCES), UsageError);
  EXPECT_THROW(throw_write_error("cannot create 'x'", ENOENT), UsageError);
  EXPECT_THROW(throw_write_error("cannot write 'x'", ENOSPC), IoError);
  EXPECT_THROW(throw_write_error("cannot write 'x'", EIO), IoError);
}

}  // namespace
}  // namespace hrssm
