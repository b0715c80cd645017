#include "world/encoder.h"

#include "common/error.h"
#include "nn/init.h"
#include "nn/matmul.h"

namespace hrssm::world {
namespace {

int64_t log2_exact(int64_t v, const char* what) {
  int64_t n = 0;
  while ((int64_t{1} << n) < v) ++n;
  if ((int64_t{1} << n) != v) throw UsageError(std::string(what) + " must be a power of two");
  return n;
}

}  // namespace

void visit(fields::Visitor& v, EncoderOptions& o) {
  v.block("encoder");
  HRSSM_FIELD(v, o, depth);
  HRSSM_FIELD(v, o, minres);
}

EncoderOptions::EncoderOptions() { fields::load_defaults(*this); }

int64_t conv_stages(int64_t image_size, int64_t minres) {
  if (minres <= 0 || image_size < minres || image_size % minres != 0)
    throw UsageError("encoder: image_size must be a multiple of minres");
  return log2_exact(image_size / minres, "encoder image_size / minres");
}

int64_t EncoderOptions::stages() const { return conv_stages(image_size, minres); }

int64_t EncoderOptions::out_channels() const { return depth << (stages() - 1); }

int64_t EncoderOptions::embed_dim() const { return out_channels() * minres * minres; }

ConvEncoderImpl::ConvEncoderImpl(const EncoderOptions& options) : options_(options) {
  convs = register_module("convs", torch::nn::ModuleList());
  norms = register_module("norms", torch::nn::ModuleList());
  int64_t in = options.channels;
  int64_t out = options.depth;
  for (int64_t s = 0; s < options.stages(); ++s) {
    // k4 s2 "same" padding on even sizes = symmetric padding 1.
    torch::nn::Conv2d conv(torch::nn::Conv2dOptions(in, out, 4).stride(2).padding(1).bias(false));
    nn::trunc_normal_init_conv(conv);
    // The input is NHWC memory viewed as NCHW (feature_map), so oneDNN runs every conv in
    // channels-last; kernels stored the same way are not reordered on each call (the encoder's
    // part of `build/bench/bench_act_parts`, equal outputs).
    conv->weight.set_data(conv->weight.contiguous(torch::MemoryFormat::ChannelsLast));
    convs->push_back(conv);
    norms->push_back(nn::ChannelLayerNorm(out));
    in = out;
    out *= 2;
  }
}

torch::Tensor ConvEncoderImpl::feature_map(const torch::Tensor& image) {
  torch::Tensor x = image.reshape({-1, image.size(-3), image.size(-2), image.size(-1)})
                        .permute({0, 3, 1, 2});
  for (size_t i = 0; i < convs->size(); ++i) {
    const torch::nn::Conv2dImpl& conv = *convs[i]->as<torch::nn::Conv2d>();
    x = nn::conv2d(x, conv.weight, {}, /*stride=*/2, /*padding=*/1);
    x = norms[i]->as<nn::ChannelLayerNorm>()->forward_silu(x);
  }
  return x;
}

torch::Tensor ConvEncoderImpl::forward(const torch::Tensor& image) {
  const auto lead = image.sizes().slice(0, image.dim() - 3);
  std::vector<int64_t> shape(lead.begin(), lead.end());
  shape.push_back(-1);
  return feature_map(image).reshape(shape);  // NCHW order: channel-major flatten
}

}  // namespace hrssm::world
