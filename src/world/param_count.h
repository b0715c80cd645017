// Trainable-parameter counts (docs/spec.md §10).
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

namespace hrssm::world {

// Number of scalar entries in the module's parameters that require grad (recursively).
int64_t count_parameters(const torch::nn::Module& module);

// The same per direct child module, by registered name (direct parameters under "<self>").
std::map<std::string, int64_t> child_parameter_counts(const torch::nn::Module& module);

}  // namespace hrssm::world
