#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/conv_transpose.h"

using namespace hrssm::nn;

TEST(ConvTransposeK4S2P1, MatchesTorchForwardAndGradients) {
  torch::manual_seed(0);
  const auto x = torch::randn({2, 5, 3, 4}, torch::requires_grad());
  const auto w = torch::randn({5, 3, 4, 4}, torch::requires_grad());
  const auto b = torch::randn({3}, torch::requires_grad());
  const auto g_out = torch::randn({2, 3, 6, 8});

  const auto ref = torch::conv_transpose2d(x, w, b, /*stride=*/2, /*padding=*/1);
  const auto ours = conv_transpose_k4s2p1(x, w, b);
  ASSERT_EQ(ours.sizes(), ref.sizes());
  EXPECT_TRUE(torch::allclose(ours, ref, 1e-4, 1e-5));

  const auto g_ref = torch::autograd::grad({ref}, {x, w, b}, {g_out});
  const auto g_ours = torch::autograd::grad({ours}, {x, w, b}, {g_out});
  for (size_t i = 0; i < 3; ++i) EXPECT_TRUE(torch::allclose(g_ours[i], g_ref[i], 1e-4, 1e-4)) << i;

  // Without bias.
  const auto nb = conv_transpose_k4s2p1(x, w, torch::Tensor());
  EXPECT_TRUE(torch::allclose(nb, torch::conv_transpose2d(x, w, {}, 2, 1), 1e-4, 1e-5));
}
