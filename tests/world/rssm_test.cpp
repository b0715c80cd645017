#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "world/param_count.h"
#include "world/rssm.h"

using namespace hrssm::world;

namespace {

RSSMOptions tiny_options() {
  RSSMOptions o;
  o.stoch = 4;
  o.classes = 5;
  o.deter = 6;
  o.hidden = 7;
  o.action_dim = 2;
  o.embed_dim = 8;
  return o;
}

bool same_state(const State& a, const State& b, double tol = 1e-6) {
  return torch::allclose(a.stoch, b.stoch, 0, tol) && torch::allclose(a.deter, b.deter, 0, tol) &&
         torch::allclose(a.logit, b.logit, 0, tol);
}

State random_state(const RSSMOptions& o, int64_t batch) {
  State s;
  s.logit = torch::randn({batch, o.stoch, o.classes});
  s.stoch = torch::one_hot(s.logit.argmax(-1), o.classes).to(torch::kFloat32);
  s.deter = torch::randn({batch, o.deter});
  return s;
}

}  // namespace

TEST(RSSM, ParameterCountAtPaperSize) {
  RSSMOptions o;
  o.action_dim = 6;
  RSSM rssm(o);
  EXPECT_EQ(count_parameters(*rssm), 5778944);
  const auto c = child_parameter_counts(*rssm);
  EXPECT_EQ(c.at("img_in"), 528384);
  EXPECT_EQ(c.at("gru"), 1575936);
  EXPECT_EQ(c.at("img_out"), 263168);
  EXPECT_EQ(c.at("obs_out"), 2360320);
  EXPECT_EQ(c.at("ims_stat") + c.at("obs_stat"), 1050624);
  EXPECT_EQ(c.at("<self>"), 512);  // W
}

TEST(RSSM, InitialStateIsTanhWAndPriorMode) {
  torch::manual_seed(0);
  RSSM rssm(tiny_options());
  {
    torch::NoGradGuard ng;
    rssm->W.copy_(torch::linspace(-1, 1, 6).unsqueeze(0));
  }
  const State s = rssm->initial(3);
  ASSERT_EQ(s.deter.sizes(), torch::IntArrayRef({3, 6}));
  ASSERT_EQ(s.stoch.sizes(), torch::IntArrayRef({3, 4, 5}));
  EXPECT_TRUE(torch::allclose(s.deter[2], torch::tanh(rssm->W[0])));
  EXPECT_EQ(s.logit.abs().max().item<float>(), 0.0f);
  const State prior = rssm->prior_from_deter(torch::tanh(rssm->W), /*sample=*/false);
  EXPECT_TRUE(torch::allclose(s.stoch[1], prior.stoch[0]));
  EXPECT_TRUE(torch::allclose(s.stoch.sum(-1), torch::ones({3, 4})));
  // Gradient reaches W.
  const auto g = torch::autograd::grad({(s.deter.sum() + (s.stoch * torch::randn({3, 4, 5})).sum())},
                                       {rssm->W})[0];
  EXPECT_GT(g.abs().sum().item<float>(), 0.0f);
}

TEST(RSSM, ObsStepResetsRowsAtIsFirst) {
  torch::manual_seed(1);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  torch::NoGradGuard ng;
  const State prev = random_state(o, 2);
  const auto action = torch::tensor({{0.7f, -0.3f}, {0.2f, 0.5f}});
  const auto embed = torch::randn({2, 8});
  const auto is_first = torch::tensor({true, false});
  auto [post, prior] = rssm->obs_step(prev, action, embed, is_first, /*sample=*/false);

  // Row 0: as if started from the initial state with a zero action.
  auto [post0, prior0] = rssm->obs_step(rssm->initial(1), torch::zeros({1, 2}), embed.narrow(0, 0, 1),
                                        torch::tensor({false}), false);
  EXPECT_TRUE(same_state(post.index_rows(torch::tensor({0L})), post0));
  EXPECT_TRUE(same_state(prior.index_rows(torch::tensor({0L})), prior0));
  // Row 1: the ordinary step from its own previous state and action.
  const State prev1 = prev.index_rows(torch::tensor({1L}));
  const State prior1 = rssm->img_step(prev1, action.narrow(0, 1, 1), false);
  EXPECT_TRUE(torch::allclose(prior.deter[1], prior1.deter[0], 0, 1e-6));
  const State post1 = rssm->posterior_from(prior1.deter, embed.narrow(0, 1, 1), false);
  EXPECT_TRUE(torch::allclose(post.logit[1], post1.logit[0], 0, 1e-5));
  // The posterior keeps the prior's deterministic state.
  EXPECT_TRUE(torch::equal(post.deter, prior.deter));
}

TEST(RSSM, ObsStepWithoutStartsIsThePlainStepFromPrev) {
  // No row starts: obs_step skips the initial state and the blend (rssm.cpp) and must give
  // exactly the prior and posterior steps from prev.
  torch::manual_seed(6);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  c10::InferenceMode inference;
  const State prev = random_state(o, 3);
  const auto action = torch::tensor({{0.7f, -0.3f}, {1.5f, 0.5f}, {-2.0f, 0.1f}});
  const auto embed = torch::randn({3, 8});
  auto [post, prior] = rssm->obs_step(prev, action, embed, torch::zeros({3}, torch::kBool), false);
  const State expected_prior = rssm->img_step(prev, action, false);
  const State expected_post = rssm->posterior_from(expected_prior.deter, embed, false);
  EXPECT_TRUE(torch::equal(prior.deter, expected_prior.deter));
  EXPECT_TRUE(torch::equal(prior.logit, expected_prior.logit));
  EXPECT_TRUE(torch::equal(post.logit, expected_post.logit));
  EXPECT_TRUE(torch::equal(post.stoch, expected_post.stoch));
}

TEST(RSSM, ActionsAreRescaledToUnitBox) {
  torch::manual_seed(2);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  const State prev = random_state(o, 1);
  auto big = torch::tensor({{3.0f, -0.4f}}, torch::requires_grad());
  const State a = rssm->img_step(prev, big, false);
  const State b = rssm->img_step(prev, torch::tensor({{1.0f, -0.4f}}), false);
  EXPECT_TRUE(torch::allclose(a.deter, b.deter, 0, 1e-6));
  // The divisor is detached: d(a/|a|)/da = 1/|a| for |a| > 1, not 0.
  const auto scaled = scale_action(big);
  const auto g = torch::autograd::grad({scaled.sum()}, {big})[0];
  EXPECT_NEAR(g[0][0].item<float>(), 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(g[0][1].item<float>(), 1.0, 1e-6);
}

TEST(RSSM, ObserveEqualsSequentialObsSteps) {
  torch::manual_seed(3);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  torch::NoGradGuard ng;
  const int64_t B = 2, T = 5;
  const auto embed = torch::randn({B, T, 8});
  const auto action = 2 * torch::randn({B, T, 2});
  auto is_first = torch::zeros({B, T}, torch::kBool);
  is_first[0][0] = true;
  is_first[1][3] = true;  // row 1 starts without is_first: observe still starts from initial
  auto [post, prior] = rssm->observe(embed, action, is_first, /*sample=*/false);
  ASSERT_EQ(post.stoch.sizes(), torch::IntArrayRef({B, T, 4, 5}));
  ASSERT_EQ(prior.deter.sizes(), torch::IntArrayRef({B, T, 6}));

  State prev = rssm->initial(B);
  for (int64_t t = 0; t < T; ++t) {
    auto first = is_first.select(1, t).clone();
    if (t == 0) first.fill_(true);
    auto [p, q] = rssm->obs_step(prev, action.select(1, t), embed.select(1, t), first, false);
    EXPECT_TRUE(same_state(post.select(1, t), p, 1e-5)) << "t=" << t;
    EXPECT_TRUE(same_state(prior.select(1, t), q, 1e-5)) << "t=" << t;
    prev = p;
  }
}

// observe's loop computes only what the recurrence needs and the prior's head after it, and
// skips the reset blend at steps where no row starts: sampled states and every parameter's
// gradient must equal those of obs_step run step by step from the same generator position.
TEST(RSSM, SampledObserveEqualsSequentialObsStepsWithGradients) {
  torch::manual_seed(5);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  const int64_t B = 3, T = 6;
  const auto embed = torch::randn({B, T, 8});
  const auto action = 2 * torch::randn({B, T, 2});
  const auto weights_post = torch::randn({B, T, 4, 5});
  const auto weights_prior = torch::randn({B, T, 4, 5});
  auto is_first = torch::zeros({B, T}, torch::kBool);
  is_first.select(1, 2).fill_(true);  // a step where every row starts
  is_first[1][4] = true;              // a step where one row starts; the others start none
  auto loss_of = [&](const State& post, const State& prior) {
    return (post.stoch * weights_post).sum() + (prior.stoch * weights_prior).sum() + post.deter.sum() +
           (prior.logit * weights_prior).sum();
  };
  auto grads = [&](const torch::Tensor& loss) {
    rssm->zero_grad();
    loss.backward();
    std::vector<torch::Tensor> g;
    for (const auto& p : rssm->parameters()) g.push_back(p.grad().clone());
    return g;
  };
  torch::manual_seed(6);
  auto [post, prior] = rssm->observe(embed, action, is_first, /*sample=*/true);
  const auto after_observe = torch::rand({3});
  const auto g_observe = grads(loss_of(post, prior));

  torch::manual_seed(6);
  std::vector<State> posts, priors;
  State prev = rssm->initial(B);
  for (int64_t t = 0; t < T; ++t) {
    auto first = is_first.select(1, t).clone();
    if (t == 0) first.fill_(true);
    auto [p, q] = rssm->obs_step(prev, action.select(1, t), embed.select(1, t), first, true);
    posts.push_back(p);
    priors.push_back(q);
    prev = p;
  }
  const auto after_steps = torch::rand({3});
  const State post_ref = State::stack(posts, 1), prior_ref = State::stack(priors, 1);
  // The same draws (the one-hots' values carry p - sg(p) rounding, so compare the indices).
  EXPECT_TRUE(torch::equal(post.stoch.argmax(-1), post_ref.stoch.argmax(-1)));
  EXPECT_TRUE(torch::equal(prior.stoch.argmax(-1), prior_ref.stoch.argmax(-1)));
  EXPECT_TRUE(same_state(post, post_ref, 1e-6));
  EXPECT_TRUE(same_state(prior, prior_ref, 1e-6));
  EXPECT_TRUE(torch::equal(after_observe, after_steps));
  const auto g_steps = grads(loss_of(post_ref, prior_ref));
  ASSERT_EQ(g_observe.size(), g_steps.size());
  for (size_t i = 0; i < g_observe.size(); ++i) {
    EXPECT_TRUE(torch::allclose(g_observe[i], g_steps[i], 1e-5, 1e-6)) << "parameter " << i;
    EXPECT_GT(g_steps[i].abs().sum().item<float>(), 0.0f) << "parameter " << i;
  }
}

TEST(RSSM, KlLossIdenticalAndFreeBits) {
  torch::manual_seed(4);
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  State post = random_state(o, 3);
  post.logit.set_requires_grad(true);
  State prior = post;
  prior.logit = post.logit.detach().clone().set_requires_grad(true);
  KLLoss kl = rssm->kl_loss(post, prior, 1.0);
  EXPECT_LT(kl.value.abs().max().item<float>(), 1e-6);
  EXPECT_NEAR(kl.dyn.item<float>(), 1.0, 1e-6);  // clipped at free = 1
  EXPECT_NEAR(kl.rep.item<float>(), 1.0, 1e-6);
  // Below one nat the clip gives zero gradient to both sides.
  const auto perturbed = (prior.logit + 0.05 * torch::randn_like(prior.logit)).detach();
  prior.logit = perturbed.clone().set_requires_grad(true);
  kl = rssm->kl_loss(post, prior, 1.0);
  ASSERT_LT(kl.value.max().item<float>(), 1.0f);
  ASSERT_GT(kl.value.max().item<float>(), 0.0f);
  auto grads = torch::autograd::grad({kl.dyn + kl.rep}, {post.logit, prior.logit});
  EXPECT_EQ(grads[0].abs().max().item<float>(), 0.0f);
  EXPECT_EQ(grads[1].abs().max().item<float>(), 0.0f);
  // Above one nat: rep gradient reaches only the posterior, dyn only the prior.
  prior.logit = (10 * torch::randn_like(perturbed)).set_requires_grad(true);
  kl = rssm->kl_loss(post, prior, 1.0);
  ASSERT_GT(kl.value.min().item<float>(), 1.0f);
  const auto g_rep = torch::autograd::grad({kl.rep}, {post.logit, prior.logit}, {}, true, false, true);
  EXPECT_GT(g_rep[0].abs().sum().item<float>(), 0.0f);
  EXPECT_FALSE(g_rep[1].defined() && g_rep[1].abs().sum().item<float>() > 0.0f);
  const auto g_dyn = torch::autograd::grad({kl.dyn}, {post.logit, prior.logit}, {}, true, false, true);
  EXPECT_FALSE(g_dyn[0].defined() && g_dyn[0].abs().sum().item<float>() > 0.0f);
  EXPECT_GT(g_dyn[1].abs().sum().item<float>(), 0.0f);
}

// Weights that are no longer finite make every categorical draw of observe a divergence
// (nn::NonFiniteLogits), the prior's deferred samples included: at once on the CPU, and at the
// next check when the checks are deferred (data-parallel ranks), never torch::multinomial's error.
TEST(RSSM, NonFiniteWeightsMakeEveryDrawOfObserveADivergence) {
  const RSSMOptions o = tiny_options();
  RSSM rssm(o);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : rssm->parameters()) p.fill_(std::numeric_limits<float>::quiet_NaN());
  }
  const int64_t B = 2, T = 3;
  const auto embed = torch::randn({B, T, 8});
  const auto action = torch::randn({B, T, 2});
  const auto is_first = torch::zeros({B, T}, torch::kBool);
  hrssm::nn::throw_if_nonfinite_sampled();  // nothing pending
  EXPECT_THROW(rssm->observe(embed, action, is_first, /*sample=*/true), hrssm::nn::NonFiniteLogits);
  hrssm::nn::defer_cpu_sampling_checks(true);
  EXPECT_NO_THROW(rssm->observe(embed, action, is_first, /*sample=*/true));
  hrssm::nn::defer_cpu_sampling_checks(false);
  EXPECT_THROW(hrssm::nn::throw_if_nonfinite_sampled(), hrssm::nn::NonFiniteLogits);
}
