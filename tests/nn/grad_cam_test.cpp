// Grad-CAM (nn/grad_cam.h): the map formula on hand-computed tensors, the autograd path on a
// target with a known gradient, and a known-answer model whose output reads one image region.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/grad_cam.h"

using namespace hrssm::nn;

namespace {

torch::Tensor t2(std::initializer_list<std::initializer_list<float>> rows) {
  std::vector<torch::Tensor> r;
  for (const auto& row : rows) r.push_back(torch::tensor(std::vector<float>(row)));
  return torch::stack(r);
}

}  // namespace

TEST(GradCam, HandComputedMap) {
  // Channel 0: A = [[1,2],[3,4]], gradient 0.5 everywhere -> alpha_0 = 0.5.
  // Channel 1: A = [[4,0],[0,-8]], gradient [[-1,-1],[-1,1]] -> alpha_1 = -0.5.
  // map = ReLU(0.5 A_0 - 0.5 A_1) = ReLU([[-1.5, 1],[1.5, 6]]) = [[0, 1],[1.5, 6]].
  const torch::Tensor a = torch::stack({t2({{1, 2}, {3, 4}}), t2({{4, 0}, {0, -8}})}).unsqueeze(0);
  const torch::Tensor g = torch::stack({t2({{0.5, 0.5}, {0.5, 0.5}}), t2({{-1, -1}, {-1, 1}})}).unsqueeze(0);
  const torch::Tensor map = grad_cam(a, g);
  ASSERT_EQ(map.sizes(), (std::vector<int64_t>{1, 2, 2}));
  EXPECT_TRUE(torch::equal(map[0], t2({{0, 1}, {1.5, 6}}))) << map;

  // A batch: each sample's map uses its own alphas (sample 1: gradients negated -> the
  // complementary ReLU side).
  const torch::Tensor both = grad_cam(torch::cat({a, a}), torch::cat({g, -g}));
  EXPECT_TRUE(torch::equal(both[0], map[0]));
  EXPECT_TRUE(torch::equal(both[1], t2({{1.5, 0}, {0, 0}}))) << both[1];
  EXPECT_THROW(grad_cam(a, g.squeeze(0)), std::invalid_argument);
}

TEST(GradCam, GradientOfTheTargetOnlyAndNoParameterGradients) {
  // y = sum_k w_k sum_ij A_kij through a conv whose weight requires grad: dy/dA_k = w_k, so
  // alpha = w and map = ReLU(sum_k w_k A_k). The conv's weight must get no .grad.
  torch::manual_seed(3);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(1, 3, 3).padding(1));
  const torch::Tensor x = torch::randn({2, 1, 5, 5});
  torch::Tensor a;
  {
    torch::NoGradGuard no_grad;
    a = conv(x);
  }
  a.requires_grad_(true);
  const torch::Tensor w = torch::tensor({1.0f, -2.0f, 0.5f}).view({1, 3, 1, 1});
  // The weight is in y's graph too, so a .backward() would give it a gradient.
  const torch::Tensor y = (w * a).sum({1, 2, 3}) + 0.0 * conv->weight.sum();
  const torch::Tensor map = grad_cam_of(a, y);
  const torch::Tensor expected = torch::relu((w * a.detach()).sum(1));
  EXPECT_TRUE(torch::allclose(map, expected, 1e-6, 1e-6));
  EXPECT_GT(map.max().item<float>(), 0.f);
  EXPECT_FALSE(conv->weight.grad().defined());
  EXPECT_FALSE(a.grad().defined());

  // A target that does not read A at all: all-zero maps, not an error.
  torch::Tensor b = a.detach().clone().requires_grad_(true);
  const torch::Tensor unrelated = conv->weight.sum() * torch::ones({2});
  EXPECT_TRUE(torch::equal(grad_cam_of(b, unrelated), torch::zeros({2, 5, 5})));
}

TEST(GradCam, UpsampleAndNormaliseHandComputed) {
  // One hot cell (0, 1) = 2 of a 2x2 map, bilinear to 4x4 with half-pixel centres: source
  // coordinates -0.25 (clamped to 0), 0.25, 0.75, 1.25 (clamped to 1) along each axis; then / 2.
  const torch::Tensor maps = torch::stack({t2({{0, 2}, {0, 0}}), torch::zeros({2, 2})});
  const torch::Tensor up = upsample_and_normalise(maps, 4, 4);
  ASSERT_EQ(up.sizes(), (std::vector<int64_t>{2, 4, 4}));
  const torch::Tensor expected = t2({{0, 0.25, 0.75, 1}, {0, 0.1875, 0.5625, 0.75}, {0, 0.0625, 0.1875, 0.25}, {0, 0, 0, 0}});
  EXPECT_TRUE(torch::allclose(up[0], expected, 0, 1e-6)) << up[0];
  EXPECT_TRUE(torch::equal(up[1], torch::zeros({4, 4})));  // all-zero stays zero (no 0/0)
}

namespace {

// A 16x16 RGB scene: a red square filling the top-left quadrant, green texture everywhere else.
torch::Tensor scene() {
  torch::Tensor img = torch::zeros({1, 3, 16, 16});
  img.index_put_({0, 1}, 0.5 + 0.5 * torch::rand({16, 16}));  // green distractor texture
  img.index_put_({0, torch::indexing::Slice(), torch::indexing::Slice(0, 8), torch::indexing::Slice(0, 8)}, 0.0);
  img.index_put_({0, 0, torch::indexing::Slice(0, 8), torch::indexing::Slice(0, 8)}, 1.0);
  return img;
}

// A stride-2 2x2 conv with two detectors, then ReLU: channel 0 = red minus green, channel 1 =
// green minus red. Activations (1, 2, 8, 8); cell (i, j) sees pixels 2i..2i+1, 2j..2j+1.
torch::Tensor detector_activations(const torch::Tensor& img) {
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(3, 2, 2).stride(2).bias(false));
  torch::NoGradGuard no_grad;
  conv->weight.zero_();
  conv->weight.index_put_({0, 0}, 1.0);
  conv->weight.index_put_({0, 1}, -1.0);
  conv->weight.index_put_({1, 1}, 1.0);
  conv->weight.index_put_({1, 0}, -1.0);
  return torch::relu(conv(img));
}

using torch::indexing::Slice;

double mass(const torch::Tensor& m, int64_t y0, int64_t y1, int64_t x0, int64_t x1) {
  return m.index({Slice(), Slice(y0, y1), Slice(x0, x1)}).sum().item<double>();
}

}  // namespace

TEST(GradCam, KnownAnswerMapLiesInTheRegionTheOutputReads) {
  torch::manual_seed(11);
  const torch::Tensor a = detector_activations(scene()).requires_grad_(true);
  // The output reads the red detector over the top-left quadrant (cells 0..3) only.
  const torch::Tensor y = a.index({Slice(), 0, Slice(0, 4), Slice(0, 4)}).sum({1, 2});
  const torch::Tensor low = grad_cam_of(a, y);  // (1, 8, 8)
  EXPECT_GT(mass(low, 0, 4, 0, 4), 0.0);
  EXPECT_EQ(low.sum().item<double>(), mass(low, 0, 4, 0, 4));  // exactly zero outside
  const torch::Tensor up = upsample_and_normalise(low, 16, 16);
  EXPECT_FLOAT_EQ(up.max().item<float>(), 1.f);
  const int64_t arg = up.flatten().argmax().item<int64_t>();
  EXPECT_LT(arg / 16, 8);
  EXPECT_LT(arg % 16, 8);
  // The red square gives equal activations in cells 0..3, so the map there is 1. Upsampled x2
  // with half-pixel centres, pixel 7 samples cell 3.25 (0.75) and pixel 8 cell 3.75 (0.25): one
  // pixel bleeds over the edge. Along an axis the mass is 7.75 inside, 0.25 outside, so the
  // quadrant holds (7.75/8)^2 of it; beyond pixel 8, exactly zero.
  EXPECT_FLOAT_EQ(up[0][0][0].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(up[0][7][0].item<float>(), 0.75f);
  EXPECT_FLOAT_EQ(up[0][8][0].item<float>(), 0.25f);
  EXPECT_NEAR(mass(up, 0, 8, 0, 8) / up.sum().item<double>(), (7.75 / 8) * (7.75 / 8), 1e-6);
  EXPECT_EQ(mass(up, 9, 16, 0, 16), 0.0);
  EXPECT_EQ(mass(up, 0, 16, 9, 16), 0.0);

  // Control: an output reading the green detector over the bottom-right quadrant moves the map
  // off the red square. (It lights every green cell, the quadrants the output does not read
  // included: Grad-CAM weighs channels, so the answer above is exact because the feature the
  // output reads exists only in its region.)
  const torch::Tensor b = a.detach().clone().requires_grad_(true);
  const torch::Tensor z = b.index({Slice(), 1, Slice(4, 8), Slice(4, 8)}).sum({1, 2});
  const torch::Tensor green = grad_cam_of(b, z);
  EXPECT_EQ(mass(green, 0, 4, 0, 4), 0.0);
  EXPECT_GT(mass(green, 4, 8, 4, 8), 0.0);
  EXPECT_GT(mass(green, 0, 4, 4, 8), 0.0);
}
