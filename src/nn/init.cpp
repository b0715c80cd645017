#include "nn/init.h"

#include <cmath>

namespace hrssm::nn {
namespace {

double std_from_fan_avg(double fan_avg) {
  return std::sqrt(1.0 / fan_avg) / kTruncNormalStdCorrection;
}

// Standard normal CDF.
double normal_cdf(double x) { return 0.5 * (1.0 + std::erf(x / std::sqrt(2.0))); }

void zero_bias(torch::Tensor& bias) {
  if (bias.defined()) {
    torch::NoGradGuard no_grad;
    bias.zero_();
  }
}

}  // namespace

void trunc_normal_(torch::Tensor weight, double std, double lo, double hi) {
  torch::NoGradGuard no_grad;
  // Inverse CDF: uniform over the CDF range of [lo, hi], mapped back through erfinv.
  const double cdf_lo = normal_cdf(lo / std);
  const double cdf_hi = normal_cdf(hi / std);
  weight.uniform_(2.0 * cdf_lo - 1.0, 2.0 * cdf_hi - 1.0);
  weight.erfinv_();
  weight.mul_(std * std::sqrt(2.0));
  weight.clamp_(lo, hi);
}

void trunc_normal_init_linear(torch::nn::Linear& layer) {
  const auto& w = layer->weight;
  const double fan_avg = 0.5 * static_cast<double>(w.size(0) + w.size(1));
  const double std = std_from_fan_avg(fan_avg);
  trunc_normal_(layer->weight, std, -2.0 * std, 2.0 * std);
  zero_bias(layer->bias);
}

void trunc_normal_init_conv(torch::Tensor weight) {
  TORCH_CHECK(weight.dim() == 4, "trunc_normal_init_conv expects a 4-D kernel");
  // k*k*(in+out)/2 is symmetric in in/out, so Conv2d (out,in,k,k) and ConvTranspose2d
  // (in,out,k,k) layouts give the same fan_avg.
  const double space = static_cast<double>(weight.size(2) * weight.size(3));
  const double fan_avg = 0.5 * space * static_cast<double>(weight.size(0) + weight.size(1));
  trunc_normal_(weight, std_from_fan_avg(fan_avg), -2.0, 2.0);
}

void trunc_normal_init_conv(torch::nn::Conv2d& conv) {
  trunc_normal_init_conv(conv->weight);
  zero_bias(conv->bias);
}

void trunc_normal_init_conv(torch::nn::ConvTranspose2d& conv) {
  trunc_normal_init_conv(conv->weight);
  zero_bias(conv->bias);
}

void uniform_init(torch::nn::Linear& layer, double scale) {
  torch::NoGradGuard no_grad;
  const auto& w = layer->weight;
  const double fan_avg = 0.5 * static_cast<double>(w.size(0) + w.size(1));
  const double limit = std::sqrt(3.0 * scale / fan_avg);
  if (limit == 0.0) {
    layer->weight.zero_();
  } else {
    layer->weight.uniform_(-limit, limit);
  }
  zero_bias(layer->bias);
}

}  // namespace hrssm::nn
