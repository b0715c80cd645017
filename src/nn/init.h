// Weight initialisers of the reference code (docs/spec.md §3.1).
//
// All draws come from torch's default generator, so the caller makes a run reproducible by
// calling torch::manual_seed(<value derived from the run seed>) before building the networks.
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// The std of a unit normal truncated at +-2 std is 0.87962566...; dividing by it makes the
// realised std of the truncated draw equal to the requested one.
constexpr double kTruncNormalStdCorrection = 0.87962566103423978;

// Truncated normal draw in place: mean 0, `std`, values restricted to [lo, hi] (absolute
// bounds, as torch.nn.init.trunc_normal_). Inverse-CDF method, draws from torch's generator.
void trunc_normal_(torch::Tensor weight, double std, double lo, double hi);

// Linear: std = sqrt(1/fan_avg)/0.8796..., truncated at +-2 std, bias 0.
void trunc_normal_init_linear(torch::nn::Linear& layer);

// Conv / transposed conv weight (any 4-D kernel): fan_avg = k*k*(in+out)/2, same std formula,
// bounds are the absolute numbers -2 and +2 (realised std ~1.137*sqrt(1/fan_avg)).
void trunc_normal_init_conv(torch::Tensor weight);
void trunc_normal_init_conv(torch::nn::Conv2d& conv);           // also zeroes the bias if any
void trunc_normal_init_conv(torch::nn::ConvTranspose2d& conv);  // also zeroes the bias if any

// Linear: U(-L, L), L = sqrt(3*scale/fan_avg); scale 0 gives an all-zero layer. Bias 0.
void uniform_init(torch::nn::Linear& layer, double scale);

}  // namespace hrssm::nn
