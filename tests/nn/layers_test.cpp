#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/grad.h"
#include "nn/layers.h"
#include "nn/matmul.h"

using namespace hrssm::nn;

namespace {

torch::Tensor manual_ln(const torch::Tensor& x, double eps) {
  const auto mean = x.mean(-1, true);
  const auto var = (x - mean).square().mean(-1, true);  // biased, as LayerNorm
  return (x - mean) / torch::sqrt(var + eps);
}

}  // namespace

TEST(LayerNorm, UsesEpsOneMinusThree) {
  torch::manual_seed(0);
  // Small-variance input, so eps 1e-3 and 1e-5 give clearly different outputs.
  const auto x = 0.02 * torch::randn({4, 8});
  auto ln = make_layer_norm(8);
  const auto y = ln(x);
  EXPECT_TRUE(torch::allclose(y, manual_ln(x, 1e-3), 1e-4, 1e-5));
  EXPECT_FALSE(torch::allclose(y, manual_ln(x, 1e-5), 1e-2, 1e-2));
  EXPECT_TRUE(torch::equal(ln->weight, torch::ones({8})));
  EXPECT_TRUE(torch::equal(ln->bias, torch::zeros({8})));
}

TEST(ChannelLayerNorm, NormalisesOverChannelsAtEveryPixel) {
  torch::manual_seed(1);
  const auto x = torch::randn({2, 5, 3, 4});
  ChannelLayerNorm norm(5);
  const auto y = norm(x);
  ASSERT_EQ(y.sizes(), x.sizes());
  const auto expected = manual_ln(x.permute({0, 2, 3, 1}), 1e-3).permute({0, 3, 1, 2});
  EXPECT_TRUE(torch::allclose(y, expected, 1e-4, 1e-5));
}

TEST(Block, LinearNoBiasThenLayerNormThenSilu) {
  torch::manual_seed(2);
  Block block(6, 4);
  EXPECT_FALSE(block->linear->bias.defined());
  const auto x = torch::randn({3, 6});
  const auto expected = torch::silu(manual_ln(torch::matmul(x, block->linear->weight.t()), 1e-3));
  EXPECT_TRUE(torch::allclose(block(x), expected, 1e-4, 1e-5));
}

TEST(MLP, ZeroOutscaleGivesZeroOutputAndCountsMatch) {
  MLP mlp(1536, 2, 512, 255, 0.0);
  const auto y = mlp(torch::randn({2, 7, 1536}));
  ASSERT_EQ(y.sizes(), torch::IntArrayRef({2, 7, 255}));
  EXPECT_EQ(y.abs().max().item<float>(), 0.0f);
  int64_t n = 0;
  for (const auto& p : mlp->parameters()) n += p.numel();
  EXPECT_EQ(n, 1181439);  // reward head, docs/spec.md §10
}

TEST(ClipGradNorm, ReturnsPreClipNormAndScales) {
  auto a = torch::zeros({2}, torch::requires_grad());
  auto b = torch::zeros({1}, torch::requires_grad());
  auto unused = torch::zeros({3}, torch::requires_grad());
  a.mutable_grad() = torch::tensor({3.0f, 0.0f});
  b.mutable_grad() = torch::tensor({4.0f});
  const auto norm = clip_grad_norm({a, b, unused}, 1.0);
  EXPECT_NEAR(norm.item<float>(), 5.0, 1e-6);
  EXPECT_NEAR(a.grad()[0].item<float>(), 3.0 / (5.0 + 1e-6), 1e-6);
  EXPECT_NEAR(b.grad()[0].item<float>(), 4.0 / (5.0 + 1e-6), 1e-6);
  // Below the threshold nothing changes.
  a.mutable_grad() = torch::tensor({0.3f, 0.0f});
  b.mutable_grad() = torch::tensor({0.4f});
  EXPECT_NEAR(clip_grad_norm({a, b}, 1000.0).item<float>(), 0.5, 1e-6);
  EXPECT_FLOAT_EQ(a.grad()[0].item<float>(), 0.3f);
}

TEST(Linear, OneRowIsTheMatrixVectorProduct) {
  torch::manual_seed(7);
  torch::nn::Linear with_bias(64, 24);
  torch::nn::Linear no_bias(torch::nn::LinearOptions(64, 24).bias(false));
  const auto x = torch::randn({1, 64}, torch::requires_grad());
  for (torch::nn::Linear layer : {with_bias, no_bias}) {
    const torch::Tensor plain = layer(x);  // sgemm
    const torch::Tensor fast = linear(layer, x);
    ASSERT_EQ(fast.sizes(), plain.sizes());
    torch::Tensor mv = torch::mv(layer->weight, x[0]);
    if (layer->bias.defined()) mv = mv + layer->bias;
    EXPECT_TRUE(torch::allclose(fast[0], mv, 1e-6, 1e-6));
    EXPECT_TRUE(torch::allclose(fast, plain, 1e-5, 1e-5));  // float noise of another summation order
    // Gradients flow as through the layer.
    const auto g_fast = torch::autograd::grad({fast.square().sum()}, {x, layer->weight});
    const auto g_plain = torch::autograd::grad({plain.square().sum()}, {x, layer->weight});
    EXPECT_TRUE(torch::allclose(g_fast[0], g_plain[0], 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(g_fast[1], g_plain[1], 1e-5, 1e-5));
    // Inference mode takes the same path.
    {
      c10::InferenceMode inference;
      EXPECT_TRUE(torch::equal(linear(layer, x.detach()), fast.detach()));
    }
    // Two rows, or a 3-D input, take the matrix product of nn/matmul.h (oneDNN or LibTorch's).
    const auto rows = torch::randn({2, 64});
    EXPECT_TRUE(torch::equal(linear(layer, rows), linear_wt(rows, layer->weight, layer->bias)));
    const auto cube = torch::randn({1, 1, 64});
    EXPECT_TRUE(torch::equal(linear(layer, cube), linear_wt(cube, layer->weight, layer->bias)));
  }
}
