// Errors the program reports to its user.
//
// UsageError: the user asked for something that cannot be (unknown task, bad option value,
// missing file). The CLI prints the message and exits with code 2.
// Any other std::exception is an internal failure: message and exit code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace hrssm {

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace hrssm
