// Running the built hrssm program from the end-to-end tests: one run with its exit code and
// captured output, and a fixture whose every test runs the program in a scratch folder of its own.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/scratch_files.h"

#ifndef HRSSM_BIN
#error "HRSSM_BIN (the path of the built hrssm) is defined by tests/CMakeLists.txt"
#endif

namespace hrssm::test_support {

struct ProgramResult {
  int code = -1;  // the exit status; -1 when a signal ended the shell
  std::string out, err;
};

// `hrssm ARGS` run inside the folder `scratch` through the shell (ARGS unquoted), its stdout
// and stderr captured in scratch/stdout.txt and scratch/stderr.txt. `shell_prefix` is shell
// text put before the program: "timeout -s KILL 1.5" (SIGKILL after 1.5 s: code 137), or
// "trap '' XFSZ; prlimit --fsize=65536" (files over 64 KiB cannot be written: a full disk).
inline ProgramResult run_program(const std::string& args, const std::filesystem::path& scratch,
                                 const std::string& shell_prefix = "") {
  const std::string cmd = "cd '" + scratch.string() + "' && " + shell_prefix + " '" HRSSM_BIN "' " + args +
                          " > stdout.txt 2> stderr.txt";
  const int status = std::system(cmd.c_str());
  ProgramResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_all(scratch / "stdout.txt");
  r.err = read_all(scratch / "stderr.txt");
  return r;
}

// A fixture: each test gets an empty folder hrssm_<suite>_<pid>_<n> (dir_), removed after it,
// and runs the program inside it with hrssm(ARGS).
class ProgramTest : public ::testing::Test {
 protected:
  ProgramResult hrssm(const std::string& args, const std::string& shell_prefix = "") const {
    return run_program(args, dir_, shell_prefix);
  }
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

 private:
  static std::string suite_name() { return ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name(); }
  ScratchDir scratch_{suite_name()};

 protected:
  const std::filesystem::path& dir_ = scratch_.path();
};

}  // namespace hrssm::test_support
