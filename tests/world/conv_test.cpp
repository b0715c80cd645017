#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <sstream>

#include "nn/bf16_product.h"
#include "world/decoder.h"
#include "world/encoder.h"
#include "world/param_count.h"

using namespace hrssm::world;

namespace {

// configs/configs.yaml's encoder block on the 64 px frames the world model gives it.
EncoderOptions paper_encoder() {
  EncoderOptions o;
  o.image_size = 64;
  return o;
}

DecoderOptions paper_decoder() {
  DecoderOptions o;
  o.image_size = 64;
  return o;
}

}  // namespace

TEST(ConvEncoder, DefaultsAreTheEmbeddedOnes) {
  const EncoderOptions e;
  EXPECT_EQ(e.depth, hrssm::config_defaults().get<int64_t>("encoder.depth"));
  EXPECT_EQ(e.depth, 32);  // docs/spec.md §3.2
  EXPECT_EQ(e.minres, 4);
  EXPECT_EQ(e.image_size, 0);  // not a config key: the world model fills it from env.size
  const DecoderOptions d;      // mirrors the encoder block
  EXPECT_EQ(d.depth, 32);
  EXPECT_EQ(d.minres, 4);
}

TEST(ConvEncoder, ShapesAndParameterCount) {
  ConvEncoder enc(paper_encoder());
  EXPECT_EQ(enc->options().embed_dim(), 4096);
  EXPECT_EQ(count_parameters(*enc), 690624);
  const auto y = enc(torch::rand({2, 3, 64, 64, 3}) - 0.5);
  EXPECT_EQ(y.sizes(), torch::IntArrayRef({2, 3, 4096}));
}

TEST(ConvEncoder, FlattensChannelMajor) {
  // Small encoder, input 8x8 -> 2 stages to minres 2: output (16 channels, 2, 2).
  EncoderOptions o;
  o.image_size = 8;
  o.depth = 8;
  o.minres = 2;
  ConvEncoder enc(o);
  const auto img = torch::rand({1, 8, 8, 3}) - 0.5;
  const auto y = enc(img);
  ASSERT_EQ(y.sizes(), torch::IntArrayRef({1, 64}));
  // Recompute the NCHW map by hand and flatten it.
  torch::Tensor x = img.permute({0, 3, 1, 2});
  for (size_t i = 0; i < 2; ++i) {
    x = enc->convs[i]->as<torch::nn::Conv2d>()->forward(x);
    x = torch::silu(enc->norms[i]->as<hrssm::nn::ChannelLayerNorm>()->forward(x));
  }
  EXPECT_TRUE(torch::allclose(y, x.reshape({1, -1})));
  // Element (c=1, h=0, w=1) sits at index c*4 + h*2 + w.
  EXPECT_FLOAT_EQ(y[0][4 + 1].item<float>(), x[0][1][0][1].item<float>());
}

TEST(ConvEncoder, KernelsAreChannelsLastAndGiveThePlainConvolution) {
  torch::manual_seed(4);
  ConvEncoder enc(paper_encoder());
  const auto img = torch::rand({1, 64, 64, 3}) - 0.5;
  torch::Tensor plain = img.permute({0, 3, 1, 2}).contiguous();
  for (size_t i = 0; i < enc->convs->size(); ++i) {
    const torch::Tensor& w = enc->convs[i]->as<torch::nn::Conv2d>()->weight;
    EXPECT_TRUE(w.is_contiguous(torch::MemoryFormat::ChannelsLast)) << "conv " << i;
    plain = torch::conv2d(plain, w.contiguous(), {}, 2, 1);
    plain = torch::silu(enc->norms[i]->as<hrssm::nn::ChannelLayerNorm>()->forward(plain));
  }
  EXPECT_TRUE(torch::allclose(enc->feature_map(img), plain, 1e-5, 1e-6));
  // A saved encoder loads into a fresh one with the same values.
  std::stringstream buffer;
  torch::save(enc, buffer);
  torch::manual_seed(5);
  ConvEncoder loaded(paper_encoder());
  torch::load(loaded, buffer);
  EXPECT_TRUE(torch::equal(loaded(img), enc(img)));
}

TEST(ConvDecoder, ShapesCountAndDefaultInitOfLastLayer) {
  torch::manual_seed(0);
  ConvDecoder dec(paper_decoder());
  EXPECT_EQ(count_parameters(*dec), 6985667);
  const auto y = dec(torch::randn({2, 3, 1536}));
  EXPECT_EQ(y.sizes(), torch::IntArrayRef({2, 3, 64, 64, 3}));
  auto last = dec->deconvs[3]->as<torch::nn::ConvTranspose2d>();
  ASSERT_TRUE(last->bias.defined());
  const double bound = 1.0 / std::sqrt(48.0);
  EXPECT_LE(last->weight.abs().max().item<double>(), bound);
  EXPECT_GT(last->weight.abs().max().item<double>(), 0.9 * bound);
  EXPECT_LE(last->bias.abs().max().item<double>(), bound);
  EXPECT_GT(last->bias.abs().max().item<double>(), 0.0);
  // Earlier deconvs: trunc-normal conv rule, no bias.
  auto first = dec->deconvs[0]->as<torch::nn::ConvTranspose2d>();
  EXPECT_FALSE(first->bias.defined());
  const double std0 = 1.1368 * std::sqrt(1.0 / (16.0 * (256 + 128) / 2.0));
  EXPECT_NEAR(first->weight.std().item<double>() / std0, 1.0, 0.03);
}

TEST(ConvDecoder, ReadsLinearOutputAsHwcThenNchw) {
  DecoderOptions o;
  o.feat_dim = 5;
  o.image_size = 8;
  o.depth = 4;
  o.minres = 2;  // 2 stages, 8 channels at 2x2
  ConvDecoder dec(o);
  const auto f = torch::randn({1, 5});
  const auto lin = dec->linear(f);  // 2*2*8 = 32
  auto x = lin.reshape({1, 2, 2, 8}).permute({0, 3, 1, 2});
  x = torch::silu(dec->norms[0]->as<hrssm::nn::ChannelLayerNorm>()->forward(
      dec->deconvs[0]->as<torch::nn::ConvTranspose2d>()->forward(x)));
  x = dec->deconvs[1]->as<torch::nn::ConvTranspose2d>()->forward(x);
  EXPECT_TRUE(torch::allclose(dec(f), x.permute({0, 2, 3, 1}), 1e-4, 1e-5));  // sub-pixel vs native deconv rounding
}

TEST(ImageNll, SumsOverPixelsAndChannels) {
  const auto pred = torch::zeros({2, 4, 4, 3});
  auto target = torch::zeros({2, 4, 4, 3});
  target[1].fill_(0.5);
  const auto nll = image_nll(pred, target);
  ASSERT_EQ(nll.sizes(), torch::IntArrayRef({2}));
  EXPECT_FLOAT_EQ(nll[0].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(nll[1].item<float>(), 0.25f * 48);
}

// image_nll keeps only the difference for its backward pass; its gradients must be autograd's
// own square() gradients bit for bit (the parity dumps depend on it), for both arguments.
TEST(ImageNll, GradientsEqualAutogradsSquareBitForBit) {
  torch::manual_seed(5);
  const auto pred0 = torch::randn({3, 2, 8, 8, 3});
  const auto target0 = torch::rand({3, 2, 8, 8, 3}) - 0.5;
  const auto weights = torch::randn({3, 2});  // a non-uniform upstream gradient
  auto pred = pred0.clone().requires_grad_(true), target = target0.clone().requires_grad_(true);
  (image_nll(pred, target) * weights).sum().backward();
  auto pred_ref = pred0.clone().requires_grad_(true), target_ref = target0.clone().requires_grad_(true);
  ((pred_ref - target_ref).square().sum({-3, -2, -1}) * weights).sum().backward();
  EXPECT_TRUE(torch::equal(image_nll(pred0, target0), (pred0 - target0).square().sum({-3, -2, -1})));
  EXPECT_TRUE(torch::equal(pred.grad(), pred_ref.grad()));
  EXPECT_TRUE(torch::equal(target.grad(), target_ref.grad()));
  EXPECT_GT(pred.grad().abs().sum().item<float>(), 0.0f);
  // Without a gradient for the target, none is built.
  auto pred2 = pred0.clone().requires_grad_(true);
  image_nll(pred2, target0).sum().backward();
  EXPECT_TRUE(torch::equal(pred2.grad(), 2 * (pred0 - target0)));
  EXPECT_THROW(image_nll(pred0, target0.slice(0, 0, 2)), c10::Error);
}

// Under precision bf16's scope (nn/bf16_product.h) each of the encoder's convolutions runs on
// bfloat16 operands; its norms stay float32.
TEST(ConvEncoder, Bf16ScopeConvolvesInBfloat16) {
  if (!hrssm::nn::cpu_has_bf16_products()) GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  torch::manual_seed(4);
  ConvEncoder enc(paper_encoder());
  const auto img = torch::rand({2, 64, 64, 3}) - 0.5;
  const torch::Tensor f32 = enc->feature_map(img);
  const hrssm::nn::CpuBf16Products scope(true);
  torch::Tensor plain = img.permute({0, 3, 1, 2});
  for (size_t i = 0; i < enc->convs->size(); ++i) {
    const torch::Tensor& w = enc->convs[i]->as<torch::nn::Conv2d>()->weight;
    plain = torch::conv2d(plain.to(torch::kBFloat16), w.to(torch::kBFloat16), {}, 2, 1).to(torch::kFloat);
    plain = enc->norms[i]->as<hrssm::nn::ChannelLayerNorm>()->forward_silu(plain);
  }
  const torch::Tensor f16 = enc->feature_map(img);
  EXPECT_TRUE(torch::equal(f16, plain));
  EXPECT_FALSE(torch::equal(f16, f32));
  EXPECT_LT(((f16 - f32).norm() / f32.norm()).item<double>(), 2e-2);
}
