// The HRSSM losses on tiny hand-made inputs (docs/spec.md §5.2, 5.3, 13).
#include <gtest/gtest.h>

#include <torch/torch.h>

#include "common/config.h"
#include "world/bisim.h"
#include "world/hrssm_losses.h"
#include "world/world_config.h"

namespace hrssm::world {
namespace {

TEST(HrssmLatentReconstruction, NormalisedSquaredErrorMeanOverSteps) {
  // n([3,4]) = [0.6, 0.8], n([0,2]) = [0, 1]: 0.36 + 0.04 = 0.4; identical rows give 0.
  torch::Tensor online = torch::tensor({3.0f, 4.0f, 1.0f, 1.0f}).view({1, 2, 2});
  torch::Tensor target = torch::tensor({0.0f, 2.0f, 5.0f, 5.0f}).view({1, 2, 2});
  EXPECT_NEAR(latent_reconstruction_loss(online, target).item<float>(), 0.4f / 2, 1e-6);
  // = 2 - 2 cos for vectors longer than eps.
  EXPECT_NEAR(latent_reconstruction_loss(online.narrow(1, 0, 1), target.narrow(1, 0, 1)).item<float>(),
              2.0f - 2.0f * 0.8f, 1e-6);
}

TEST(HrssmLatentReconstruction, NormsBelowEpsAreDividedByEps) {
  // ||[1e-4, 0]|| < 1e-3: n = [0.1, 0]; target n = [1, 0]: (0.9)^2 = 0.81.
  torch::Tensor online = torch::tensor({1e-4f, 0.0f}).view({1, 2});
  torch::Tensor target = torch::tensor({7.0f, 0.0f}).view({1, 2});
  EXPECT_NEAR(latent_reconstruction_loss(online, target).item<float>(), 0.81f, 1e-5);
}

TEST(HrssmLatentReconstruction, GradientOnlyThroughOnline) {
  torch::Tensor online = torch::tensor({3.0f, 4.0f}).view({1, 2}).requires_grad_();
  torch::Tensor target = torch::tensor({0.0f, 2.0f}).view({1, 2}).requires_grad_();
  latent_reconstruction_loss(online, target.detach()).backward();
  ASSERT_TRUE(online.grad().defined());
  EXPECT_GT(online.grad().abs().sum().item<float>(), 0.0f);
  EXPECT_FALSE(target.grad().defined());
}

// B = 1, T = 3, 2-d features: rows t = 0, 1 (N = 2). Hand computation in the comments.
struct BisimCase {
  torch::Tensor x = torch::tensor({2.0f, 0.0f, 0.0f, 3.0f, 9.0f, 9.0f}).view({1, 3, 2});   // n: e0, e1
  torch::Tensor y = torch::tensor({1.0f, 0.0f, 5.0f, 0.0f, 9.0f, 9.0f}).view({1, 3, 2});   // n: e0, e0
  torch::Tensor xn = torch::tensor({9.0f, 9.0f, 4.0f, 0.0f, 0.0f, 1.0f}).view({1, 3, 2});  // t=1,2: e0, e1
  torch::Tensor yn = torch::tensor({9.0f, 9.0f, 0.0f, 2.0f, 0.0f, 7.0f}).view({1, 3, 2});  // t=1,2: e1, e1
  torch::Tensor reward = torch::tensor({0.0f, 2.0f, 0.5f}).view({1, 3});
  torch::Tensor is_first = torch::tensor({true, false, true}).view({1, 3});
};

double huber(double d) { return std::abs(d) < 1.0 ? 0.5 * d * d : std::abs(d) - 0.5; }

TEST(HrssmBisim, DefaultsAreTheEmbeddedOnes) {
  const BisimOptions o;
  EXPECT_DOUBLE_EQ(o.simsr_discount, config_defaults().get<double>("hrssm.simsr_discount"));
  EXPECT_DOUBLE_EQ(o.simsr_discount, 0.99);  // docs/spec.md §5.3
  EXPECT_FALSE(o.simsr_reward_next);         // the reference's behaviour
  EXPECT_FALSE(o.simsr_skip_boundaries);
  EXPECT_DOUBLE_EQ(o.simsr_reward_scale, 1.0);  // every DMC task's factor, not the key's -1
}

TEST(HrssmBisim, HandComputedLoss) {
  BisimCase c;
  const BisimTerms t = bisim_loss(c.x, c.y, c.xn, c.yn, c.reward, {}, BisimOptions{});
  // D = 1 - <nx_i, ny_j> = [[0, 0], [1, 1]]; Dnext = [[1, 1], [0, 0]]; Dr = [[0, 2], [2, 0]].
  const torch::Tensor d = torch::tensor({0.0f, 0.0f, 1.0f, 1.0f}).view({2, 2});
  const torch::Tensor dn = torch::tensor({1.0f, 1.0f, 0.0f, 0.0f}).view({2, 2});
  const torch::Tensor dr = torch::tensor({0.0f, 2.0f, 2.0f, 0.0f}).view({2, 2});
  EXPECT_TRUE(t.distance.allclose(d, 1e-6, 1e-6));
  EXPECT_TRUE(t.next_distance.allclose(dn, 1e-6, 1e-6));
  EXPECT_TRUE(t.reward_distance.allclose(dr, 1e-6, 1e-6));
  EXPECT_TRUE(t.target.allclose(dr + 0.99 * dn, 1e-6, 1e-6));
  // D - target = [[-0.99, -2.99], [-1, 1]].
  const double expected = (huber(-0.99) + huber(-2.99) + huber(-1.0) + huber(1.0)) / 4.0;
  EXPECT_NEAR(t.loss.item<float>(), expected, 1e-6);
  EXPECT_NEAR(expected, 0.9950125, 1e-9);
}

TEST(HrssmBisim, CorrectedRewardIndexAndBoundaryMask) {
  BisimCase c;
  BisimOptions next;
  next.simsr_reward_next = true;  // r = [2, 0.5]: Dr = [[0, 1.5], [1.5, 0]]
  const BisimTerms t = bisim_loss(c.x, c.y, c.xn, c.yn, c.reward, {}, next);
  // D - target = [[-0.99, -2.49], [-0.5, 1]].
  EXPECT_NEAR(t.loss.item<float>(), (huber(-0.99) + huber(-2.49) + huber(-0.5) + huber(1.0)) / 4.0, 1e-6);

  BisimOptions skip;
  skip.simsr_skip_boundaries = true;  // is_first at t = 2: row/column 1 leaves the mean
  const BisimTerms s = bisim_loss(c.x, c.y, c.xn, c.yn, c.reward, c.is_first, skip);
  EXPECT_NEAR(s.loss.item<float>(), huber(-0.99), 1e-6);
}

TEST(HrssmBisim, DiscountScalesTheNextStepDistance) {
  BisimCase c;
  BisimOptions o;
  o.simsr_discount = 0.5;
  const BisimTerms t = bisim_loss(c.x, c.y, c.xn, c.yn, c.reward, {}, o);
  EXPECT_NEAR(t.loss.item<float>(), (huber(-0.5) + huber(-2.5) + huber(-1.0) + huber(1.0)) / 4.0, 1e-6);
}

TEST(HrssmBisim, RewardScaleAppliesToTheRewardDistanceOnly) {
  // maniskill-tasks.md §1: lift_cube's rewards enter the loss as r / 6.5 * 2.
  BisimCase c;
  BisimOptions o;
  o.simsr_reward_scale = 2.0 / 6.5;  // Dr = [[0, 4/6.5], [4/6.5, 0]]
  const BisimTerms t = bisim_loss(c.x, c.y, c.xn, c.yn, c.reward, {}, o);
  const double r = 4.0 / 6.5;
  EXPECT_NEAR(t.reward_distance[0][1].item<float>(), r, 1e-6);
  // D - target = [[-0.99, -0.99 - r], [1 - r, 1]].
  EXPECT_NEAR(t.loss.item<float>(), (huber(-0.99) + huber(-0.99 - r) + huber(1.0 - r) + huber(1.0)) / 4.0, 1e-6);
  EXPECT_FLOAT_EQ(c.reward[0][1].item<float>(), 2.0f);  // the stored rewards are untouched
}

TEST(HrssmBisim, RewardScaleIsTheConfigsNumber) {
  // The run setup resolves -1 (the task's factor; tests/cli/task_env_defaults_test.cpp); the world
  // reads the number it is given, and an unresolved -1 as 1.
  auto scale = [](const std::vector<std::string>& sets) {
    return world_model_options(Config::load({}, sets), "hrssm", 7, torch::kCPU).bisim.simsr_reward_scale;
  };
  EXPECT_DOUBLE_EQ(scale({"task=turn_faucet", "hrssm.simsr_reward_scale=0.25"}), 0.25);
  EXPECT_DOUBLE_EQ(scale({"task=turn_faucet", "hrssm.simsr_reward_scale=1"}), 1.0);
  EXPECT_DOUBLE_EQ(scale({"task=turn_faucet"}), 1.0);
}

TEST(HrssmBisim, GradientOnlyThroughCurrentFeatures) {
  BisimCase c;
  // Generic features (the hand case sits where the row gradients cancel).
  torch::manual_seed(3);
  torch::Tensor x = torch::randn({2, 4, 5}).requires_grad_();
  torch::Tensor y = torch::randn({2, 4, 5});
  torch::Tensor xn = torch::randn({2, 4, 5}).requires_grad_();
  torch::Tensor yn = torch::randn({2, 4, 5}).requires_grad_();
  torch::Tensor r = torch::rand({2, 4}).requires_grad_();
  const BisimTerms t = bisim_loss(x, y, xn, yn, r, {}, BisimOptions{});
  EXPECT_FALSE(t.target.requires_grad());
  t.loss.backward();
  ASSERT_TRUE(x.grad().defined());
  EXPECT_GT(x.grad().abs().sum().item<float>(), 0.0f);
  // The last step is not a "current" state: no gradient there.
  EXPECT_EQ(x.grad().select(1, 3).abs().sum().item<float>(), 0.0f);
  EXPECT_FALSE(xn.grad().defined());
  EXPECT_FALSE(yn.grad().defined());
  EXPECT_FALSE(r.grad().defined());
}

TEST(HrssmBisim, CosineDistanceMatrix) {
  torch::Tensor a = torch::tensor({1.0f, 1.0f, 0.0f, 2.0f}).view({2, 2});
  torch::Tensor b = torch::tensor({3.0f, 0.0f}).view({1, 2});
  const torch::Tensor d = cosine_distance_matrix(a, b);
  ASSERT_EQ(d.sizes(), (std::vector<int64_t>{2, 1}));
  EXPECT_NEAR(d[0][0].item<float>(), 1.0f - 1.0f / std::sqrt(2.0f), 1e-6);
  EXPECT_NEAR(d[1][0].item<float>(), 1.0f, 1e-6);
}

}  // namespace
}  // namespace hrssm::world
