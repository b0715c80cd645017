// Process settings that CUDA LibTorch reads once, at its first use: set before the first CUDA
// operation (cli/run_setup.cpp and bench/train_step.cpp call them first thing).
#pragma once

#include <string>

namespace hrssm::nn {

// cuBLAS needs a fixed workspace for reproducible results; with deterministic algorithms on
// (deterministic_run, warn-only) LibTorch warns at every cuBLAS call while it is unset.
inline constexpr const char* kCublasWorkspaceVariable = "CUBLAS_WORKSPACE_CONFIG";
inline constexpr const char* kCublasWorkspaceDefault = ":4096:8";

// Sets CUBLAS_WORKSPACE_CONFIG to ":4096:8" unless the environment already names a value (the
// user's wins). Returns the value in effect.
std::string set_cublas_workspace_default();

// Routes LibTorch's warnings of the calling thread (autograd replays its workers' warnings there)
// to stderr, each distinct message once: a warning raised by every kernel call would otherwise
// fill the log. Idempotent. Returns how many repeats were swallowed so far.
void print_each_warning_once();
long long swallowed_warning_repeats();

}  // namespace hrssm::nn
