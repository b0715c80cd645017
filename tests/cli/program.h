// Running the hrssm program from the end-to-end tests.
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

namespace hrssm::testing {

struct ProgramResult {
  int code = -1;
  std::string out, err;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `hrssm ARGS` run inside the folder `scratch` through the shell (ARGS unquoted), its stdout
// and stderr captured in scratch/stdout.txt and scratch/stderr.txt. `shell_prefix` is shell
// text put before the program: "timeout -s KILL 1.5" (SIGKILL after 1.5 s: code 137), or
// "trap '' XFSZ; prlimit --fsize=65536" (files over 64 KiB cannot be written: a full disk).
inline ProgramResult run_program(const std::string& args, const std::filesystem::path& scratch,
                                 const std::string& shell_prefix = "") {
  const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = "cd '" + scratch.string() + "' && " + shell_prefix + " '" HRSSM_BIN "' " + args +
                          " > stdout.txt 2> stderr.txt";
  const int status = std::system(cmd.c_str());
  ProgramResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace hrssm::testing
