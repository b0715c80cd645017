#include "world/decoder.h"

#include "common/error.h"
#include "nn/conv_transpose.h"
#include "nn/init.h"
#include "nn/layers.h"
#include "world/encoder.h"

namespace hrssm::world {

// The decoder mirrors the encoder: its defaults are the `encoder` block's depth and minres.
void visit(fields::Visitor& v, DecoderOptions& o) {
  v.block("encoder");
  HRSSM_FIELD(v, o, depth);
  HRSSM_FIELD(v, o, minres);
}

DecoderOptions::DecoderOptions() { fields::load_defaults(*this); }

int64_t DecoderOptions::stages() const { return conv_stages(image_size, minres); }

int64_t DecoderOptions::in_channels() const { return depth << (stages() - 1); }

ConvDecoderImpl::ConvDecoderImpl(const DecoderOptions& options) : options_(options) {
  const int64_t stages = options.stages();
  const int64_t c0 = options.in_channels();
  linear = register_module("linear", torch::nn::Linear(options.feat_dim, c0 * options.minres * options.minres));
  nn::trunc_normal_init_linear(linear);
  deconvs = register_module("deconvs", torch::nn::ModuleList());
  norms = register_module("norms", torch::nn::ModuleList());
  int64_t in = c0;
  for (int64_t s = 0; s < stages; ++s) {
    const bool last = s == stages - 1;
    const int64_t out = last ? options.channels : in / 2;
    torch::nn::ConvTranspose2d deconv(
        torch::nn::ConvTranspose2dOptions(in, out, 4).stride(2).padding(1).bias(last));
    // The reference passes the last layer to a Linear-only uniform initialiser, so it keeps
    // PyTorch's default init (kaiming_uniform(a=sqrt(5)), which LibTorch applies on construction).
    if (!last) {
      nn::trunc_normal_init_conv(deconv);
      norms->push_back(nn::ChannelLayerNorm(out));
    }
    deconvs->push_back(deconv);
    in = out;
  }
}

torch::Tensor ConvDecoderImpl::forward(const torch::Tensor& feat) {
  const auto lead = feat.sizes().slice(0, feat.dim() - 1);
  const int64_t r = options_.minres;
  // The linear output is read as (minres, minres, C) with channel fastest, then made NCHW.
  torch::Tensor x = nn::linear(linear, feat.reshape({-1, feat.size(-1)}))
                        .reshape({-1, r, r, options_.in_channels()})
                        .permute({0, 3, 1, 2});
  const size_t n = deconvs->size();
  for (size_t i = 0; i < n; ++i) {
    const auto* deconv = deconvs[i]->as<torch::nn::ConvTranspose2d>();
    x = nn::conv_transpose_k4s2p1(x, deconv->weight, deconv->bias);
    if (i + 1 < n) x = norms[i]->as<nn::ChannelLayerNorm>()->forward_silu(x);
  }
  std::vector<int64_t> shape(lead.begin(), lead.end());
  shape.insert(shape.end(), {options_.image_size, options_.image_size, options_.channels});
  return x.permute({0, 2, 3, 1}).reshape(shape);
}

namespace {

// sum over (H, W, C) of (predicted - target)^2, keeping one image-sized tensor for the backward
// pass: the difference. Autograd's own square() backward (pow_backward in LibTorch's
// FunctionsManual.cpp) builds self.pow(1), 2 * that and grad * that: three image-sized tensors
// where the world model's backward starts, the step's memory peak (docs/changelog.md, "Training
// step"). The gradient rounds the same: (d * g) * 2 and g * (2 * d) differ only by exact doublings.
struct SquaredErrorSum : public torch::autograd::Function<SquaredErrorSum> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& predicted,
                               const torch::Tensor& target) {
    torch::Tensor diff = predicted - target;
    ctx->save_for_backward({diff});
    return diff.square().sum({-3, -2, -1});
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor diff = ctx->get_saved_variables()[0];
    torch::Tensor d_predicted = diff * grads[0].unsqueeze(-1).unsqueeze(-1).unsqueeze(-1);
    d_predicted.mul_(2);
    torch::Tensor d_target = ctx->needs_input_grad(1) ? -d_predicted : torch::Tensor();
    return {d_predicted, d_target};
  }
};

}  // namespace

torch::Tensor image_nll(const torch::Tensor& predicted, const torch::Tensor& target) {
  TORCH_CHECK(predicted.dim() >= 3 && predicted.sizes() == target.sizes(),
              "image_nll needs predicted and target of one shape (..., H, W, C)");
  return SquaredErrorSum::apply(predicted, target);
}

}  // namespace hrssm::world
