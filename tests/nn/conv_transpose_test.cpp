#include <gtest/gtest.h>
#include <torch/torch.h>

#include <utility>
#include <vector>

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

// The decoder's case: channels-last maps (its LayerNorm reads NHWC rows), sizes from 1x1 up, a
// gradient that is not contiguous; the output is channels-last in memory.
TEST(ConvTransposeK4S2P1, ChannelsLastMapsOfEverySizeMatchTorch) {
  torch::manual_seed(1);
  for (const auto& [h, w] : std::vector<std::pair<int64_t, int64_t>>{{1, 1}, {1, 3}, {4, 4}, {5, 2}}) {
    const auto x = torch::randn({3, 6, h, w}).contiguous(torch::MemoryFormat::ChannelsLast).requires_grad_();
    const auto wt = torch::randn({6, 4, 4, 4}, torch::requires_grad());
    const auto b = torch::randn({4}, torch::requires_grad());
    const auto g_out = torch::randn({3, 2 * h, 2 * w, 4}).permute({0, 3, 1, 2});
    const auto ref = torch::conv_transpose2d(x, wt, b, 2, 1);
    const auto ours = conv_transpose_k4s2p1(x, wt, b);
    ASSERT_EQ(ours.sizes(), ref.sizes()) << h << "x" << w;
    EXPECT_TRUE(ours.is_contiguous(torch::MemoryFormat::ChannelsLast)) << h << "x" << w;
    EXPECT_LT((ours - ref).abs().max().item<double>(), 1e-4) << h << "x" << w;
    const auto g_ref = torch::autograd::grad({ref}, {x, wt, b}, {g_out});
    const auto g_ours = torch::autograd::grad({ours}, {x, wt, b}, {g_out});
    for (size_t i = 0; i < 3; ++i)
      EXPECT_LT((g_ours[i] - g_ref[i]).abs().max().item<double>(), 1e-3 * (1.0 + g_ref[i].abs().max().item<double>()))
          << h << "x" << w << " grad " << i;
  }
}
