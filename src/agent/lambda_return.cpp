#include "agent/lambda_return.h"

#include <vector>

namespace hrssm::agent {

torch::Tensor lambda_returns(const torch::Tensor& reward, const torch::Tensor& cont,
                             const torch::Tensor& value, double lambda) {
  const int64_t horizon = reward.size(0);
  // The one-step part that does not depend on later returns, for all k at once.
  const torch::Tensor next_reward = reward.slice(0, 1);
  const torch::Tensor next_cont = cont.slice(0, 1);
  const torch::Tensor next_value = value.slice(0, 1);
  const torch::Tensor base = next_reward + next_cont * next_value * (1.0 - lambda);
  std::vector<torch::Tensor> returns(horizon - 1);
  torch::Tensor later = value[horizon - 1];  // bootstrap from the critic at the last state
  for (int64_t k = horizon - 2; k >= 0; --k) {
    later = base[k] + next_cont[k] * lambda * later;
    returns[k] = later;
  }
  return torch::stack(returns, 0);
}

torch::Tensor imagination_weights(const torch::Tensor& cont) {
  const torch::Tensor c = cont.detach();
  const torch::Tensor shifted = torch::cat({torch::ones_like(c.slice(0, 0, 1)), c.slice(0, 0, -1)}, 0);
  return torch::cumprod(shifted, 0);
}

}  // namespace hrssm::agent
