// Running the built program from a test: `hrssm <args>` with stdout and stderr captured in files
// of a scratch folder, and the exit code.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#ifndef HRSSM_BIN
#error "HRSSM_BIN (the path of the built hrssm) is defined by tests/CMakeLists.txt"
#endif

namespace hrssm::test_support {

struct ProgramResult {
  int code = -1;  // the exit code; -1 when the program did not exit normally
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs HRSSM_BIN with `args` (through the shell, unquoted); the output goes to
// scratch/stdout.txt and scratch/stderr.txt.
inline ProgramResult run_hrssm(const std::filesystem::path& scratch, const std::string& args) {
  const std::filesystem::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = std::string(HRSSM_BIN) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  ProgramResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace hrssm::test_support
