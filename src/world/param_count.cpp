#include "world/param_count.h"

namespace hrssm::world {

int64_t count_parameters(const torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters(/*recurse=*/true)) {
    if (p.requires_grad()) n += p.numel();
  }
  return n;
}

std::map<std::string, int64_t> child_parameter_counts(const torch::nn::Module& module) {
  std::map<std::string, int64_t> counts;
  for (const auto& child : module.named_children()) counts[child.key()] = count_parameters(*child.value());
  int64_t own = 0;
  for (const auto& p : module.parameters(/*recurse=*/false)) {
    if (p.requires_grad()) own += p.numel();
  }
  if (own > 0) counts["<self>"] = own;
  return counts;
}

}  // namespace hrssm::world
