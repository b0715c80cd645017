#include "nn/cuda_setup.h"

#include <c10/util/Exception.h>
#include <torch/version.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>

namespace hrssm::nn {
namespace {

// LibTorch 2.0 made c10::Warning a class and moved the handler functions to c10::WarningUtils.
class OnceWarningHandler : public c10::WarningHandler {
 public:
#if TORCH_VERSION_MAJOR >= 2
  void process(const c10::Warning& warning) override { emit(warning.msg()); }
#else
  void process(const c10::SourceLocation&, const std::string& msg, bool) override { emit(msg); }
#endif
  long long repeats() const { return repeats_.load(); }

 private:
  void emit(const std::string& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!seen_.insert(msg).second) {
      ++repeats_;
      return;
    }
    std::fprintf(stderr, "hrssm: LibTorch warning (shown once): %s\n", msg.c_str());
  }
  std::mutex mutex_;
  std::set<std::string> seen_;
  std::atomic<long long> repeats_{0};
};

OnceWarningHandler& once_handler() {
  static OnceWarningHandler handler;  // lives as long as the process (the handler API's contract)
  return handler;
}

}  // namespace

std::string set_cublas_workspace_default() {
  const char* current = std::getenv(kCublasWorkspaceVariable);
  if (current && *current) return current;
  ::setenv(kCublasWorkspaceVariable, kCublasWorkspaceDefault, /*overwrite=*/1);
  return kCublasWorkspaceDefault;
}

void print_each_warning_once() {
#if TORCH_VERSION_MAJOR >= 2
  c10::WarningUtils::set_warning_handler(&once_handler());
#else
  c10::Warning::set_warning_handler(&once_handler());
#endif
}

long long swallowed_warning_repeats() { return once_handler().repeats(); }

}  // namespace hrssm::nn
