// The CPU LayerNorm kernels behind nn/norm.h, on (m, n) contiguous float rows: LayerNorm alone,
// fused with the SiLU after it, or with the layer-norm GRU cell's gates; forward and backward.
// The rows are split over at::parallel_for's threads; results do not depend on how (the weight
// and bias gradients are summed per chunk of rows and the chunks added in a fixed order).
#pragma once

#include <torch/torch.h>

namespace hrssm::nn::cpu {

// y = layer_norm(x) (silu of it with `silu`) for the rows of x; the row means and rstds into
// mean and rstd (m floats each) unless they are null.
void layer_norm_forward(const torch::Tensor& x, const torch::Tensor& g, const torch::Tensor& b, torch::Tensor& y,
                        float* mean, float* rstd, bool silu, double eps);

// The gradients for output gradient dout (m, n): of x into dx when dx is defined, and of the
// weight and bias into dg, db (n each) when wgrad. mean, rstd: what the forward kept.
void layer_norm_backward(const torch::Tensor& x, const torch::Tensor& dout, const torch::Tensor& g,
                         const torch::Tensor& b, const torch::Tensor& mean, const torch::Tensor& rstd,
                         torch::Tensor& dx, bool wgrad, torch::Tensor& dg, torch::Tensor& db, bool silu);

// out (m, d) = the GRU update from z (m, 3 d) and h (m, d) (nn::layer_norm_gru's formula); mean
// and rstd of the z rows as in layer_norm_forward.
void layer_norm_gru_forward(const torch::Tensor& z, const torch::Tensor& g, const torch::Tensor& b,
                            const torch::Tensor& h, torch::Tensor& out, float* mean, float* rstd, double eps);

// Its gradients for dout (m, d): of z into dz and of h into dh where those are defined, of the
// weight and bias into dg, db when wgrad; the gates are recomputed from z, h and the statistics.
void layer_norm_gru_backward(const torch::Tensor& z, const torch::Tensor& g, const torch::Tensor& b,
                             const torch::Tensor& h, const torch::Tensor& dout, const torch::Tensor& mean,
                             const torch::Tensor& rstd, torch::Tensor& dz, torch::Tensor& dh, bool wgrad,
                             torch::Tensor& dg, torch::Tensor& db);

}  // namespace hrssm::nn::cpu
