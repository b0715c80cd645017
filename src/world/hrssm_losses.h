// The HRSSM latent-reconstruction loss (docs/spec.md §5.2 L_mbr, paper eq. rec_loss) and the
// feature normalisation shared by the paper's normalised-predictor ablation.
#pragma once

#include <torch/torch.h>

namespace hrssm::world {

// v / max(||v||_2, eps) over the last axis (torch.nn.functional.normalize).
torch::Tensor l2_normalize(const torch::Tensor& v, double eps);

// mean over the leading axes of sum_d (n(online) - n(target))_d^2 with n = l2_normalize(., eps),
// eps 1e-3 as the reference (= 2 - 2 cos when neither norm is below eps). online (..., P) carries
// the gradient; target (..., P) is used as given (the caller passes the EMA projection).
torch::Tensor latent_reconstruction_loss(const torch::Tensor& online, const torch::Tensor& target,
                                         double eps = 1e-3);

}  // namespace hrssm::world
