// Errors the program reports to its user.
//
// UsageError: the user asked for something that cannot be (unknown task, bad option value,
// missing file). The CLI prints the message and exits with code 2.
// IoError: the system refused a read or write that should have worked (disk full, file size
// limit, I/O error). The CLI prints the message and exits with kIoErrorExitCode (sysexits.h's
// EX_IOERR), so scripts can tell it from bad input and from bugs.
// Any other std::exception is an internal failure: message and exit code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace hrssm {

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(what) {}
};

inline constexpr int kIoErrorExitCode = 74;

}  // namespace hrssm
