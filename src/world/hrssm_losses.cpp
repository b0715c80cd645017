#include "world/hrssm_losses.h"

namespace hrssm::world {

torch::Tensor l2_normalize(const torch::Tensor& v, double eps) {
  namespace F = torch::nn::functional;
  return F::normalize(v, F::NormalizeFuncOptions().p(2).dim(-1).eps(eps));
}

torch::Tensor latent_reconstruction_loss(const torch::Tensor& online, const torch::Tensor& target,
                                         double eps) {
  return (l2_normalize(online, eps) - l2_normalize(target, eps)).pow(2).sum(-1).mean();
}

}  // namespace hrssm::world
