#include <gtest/gtest.h>
#include <torch/torch.h>

#include "agent/lambda_return.h"

namespace hrssm::agent {
namespace {

// Three imagined states, one trajectory: r = (0, 1, 2), c = (0.9, 0.8, 0.5), v = (10, 20, 30).
struct HandExample {
  torch::Tensor reward = torch::tensor({0.0, 1.0, 2.0}).view({3, 1});
  torch::Tensor cont = torch::tensor({0.9, 0.8, 0.5}).view({3, 1});
  torch::Tensor value = torch::tensor({10.0, 20.0, 30.0}).view({3, 1});
};

TEST(LambdaReturns, HandExample) {
  HandExample e;
  const torch::Tensor r = lambda_returns(e.reward, e.cont, e.value, 0.5);
  ASSERT_EQ(r.sizes(), (std::vector<int64_t>{2, 1}));
  // R_1 = r_2 + c_2 v_2 = 2 + 0.5 * 30 = 17
  EXPECT_NEAR(r[1][0].item<double>(), 17.0, 1e-5);
  // R_0 = r_1 + c_1 (0.5 v_1 + 0.5 R_1) = 1 + 0.8 * (10 + 8.5) = 15.8
  EXPECT_NEAR(r[0][0].item<double>(), 15.8, 1e-5);
}

TEST(LambdaReturns, LambdaOneIsMonteCarloAndZeroIsTd) {
  HandExample e;
  EXPECT_NEAR(lambda_returns(e.reward, e.cont, e.value, 1.0)[0][0].item<double>(), 1 + 0.8 * 17, 1e-5);
  EXPECT_NEAR(lambda_returns(e.reward, e.cont, e.value, 0.0)[0][0].item<double>(), 1 + 0.8 * 20, 1e-5);
}

TEST(LambdaReturns, ColumnsAreIndependentAndGradientsFlow) {
  HandExample e;
  torch::Tensor reward = torch::cat({e.reward, 2 * e.reward}, 1).requires_grad_(true);
  torch::Tensor cont = torch::cat({e.cont, e.cont}, 1);
  torch::Tensor value = torch::cat({e.value, e.value}, 1).requires_grad_(true);
  torch::Tensor r = lambda_returns(reward, cont, value, 0.5);
  EXPECT_NEAR(r[0][1].item<double>(), 2 + 0.8 * (10 + 0.5 * (4 + 15)), 1e-5);
  r[0][0].backward();
  // dR_0/dr_1 = 1, dR_0/dr_2 = c_1 * λ = 0.4, the start reward is never used.
  EXPECT_NEAR(reward.grad()[0][0].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(reward.grad()[1][0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(reward.grad()[2][0].item<double>(), 0.4, 1e-6);
  // dR_0/dv_2 = c_1 λ c_2 = 0.8 * 0.5 * 0.5; dR_0/dv_1 = c_1 (1 - λ) = 0.4
  EXPECT_NEAR(value.grad()[2][0].item<double>(), 0.2, 1e-6);
  EXPECT_NEAR(value.grad()[1][0].item<double>(), 0.4, 1e-6);
  EXPECT_NEAR(value.grad()[1][1].item<double>(), 0.0, 1e-6);
}

TEST(ImaginationWeights, CumulativeProductIncludesStartContinue) {
  HandExample e;
  const torch::Tensor w = imagination_weights(e.cont.clone().requires_grad_(true));
  EXPECT_FALSE(w.requires_grad());
  EXPECT_NEAR(w[0][0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(w[1][0].item<double>(), 0.9, 1e-6);
  EXPECT_NEAR(w[2][0].item<double>(), 0.72, 1e-6);
}

}  // namespace
}  // namespace hrssm::agent
