#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <torch/torch.h>

#include "agent/actor_critic.h"
#include "agent/lambda_return.h"
#include "world/world_model.h"
#include "world/param_count.h"

namespace hrssm::agent {
namespace {

constexpr int64_t kActions = 2;

world::WorldModelOptions tiny_model() {
  auto o = world::WorldModelOptions::small(kActions, 16);
  o.encoder.depth = 2;
  o.decoder.depth = 2;
  o.rssm.stoch = 4;
  o.rssm.classes = 4;
  o.rssm.deter = 16;
  o.rssm.hidden = 16;
  o.heads.units = 16;
  return o;
}

ActorCriticOptions tiny_behavior(int64_t feat_dim) {
  ActorCriticOptions o;
  o.actor.feat_dim = feat_dim;
  o.actor.action_dim = kActions;
  o.actor.units = 16;
  o.critic.in = feat_dim;
  o.critic.units = 16;
  o.behavior.horizon = 5;
  o.actor.lr = o.critic.lr = 1e-3;
  return o;
}

world::State start_states(world::WorldModel& model, int64_t b, int64_t t) {
  torch::NoGradGuard g;
  world::State s = model.initial(b * t);
  return s.unflatten_batch({b, t}).detach();
}

std::vector<torch::Tensor> snapshot(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> out;
  for (const auto& p : params) out.push_back(p.detach().clone());
  return out;
}

bool changed(const std::vector<torch::Tensor>& before, const std::vector<torch::Tensor>& after) {
  for (size_t i = 0; i < before.size(); ++i)
    if (!torch::equal(before[i], after[i].detach())) return true;
  return false;
}

TEST(ActorCritic, ActorMatchesSpecParameterCount) {
  // Spec 10: the actor at feat 1536, units 512, A = 6 has 1,056,780 parameters.
  ActorOptions o;
  o.action_dim = 6;
  EXPECT_EQ(world::count_parameters(*Actor(o)), 1056780);
}

TEST(ActorCritic, ImaginationShapesAndActionsSeenByTheModel) {
  torch::manual_seed(1);
  world::WorldModel model(tiny_model());
  ActorCritic ac(tiny_behavior(model.feat_dim()));
  const world::State start = model.initial(6);
  const Imagination im = ac->imagine(model, start);
  EXPECT_EQ(im.feats().sizes(), (std::vector<int64_t>{5, 6, model.feat_dim()}));
  EXPECT_EQ(im.actions.sizes(), (std::vector<int64_t>{5, 6, kActions}));
  EXPECT_EQ(im.entropy.sizes(), (std::vector<int64_t>{5, 6}));
  const world::State states = im.states();
  EXPECT_EQ(states.deter.sizes(), (std::vector<int64_t>{5, 6, 16}));
  EXPECT_EQ(states.stoch.sizes(), start.stoch.unsqueeze(0).expand({5, -1, -1, -1}).sizes());
  EXPECT_FALSE(states.logit.defined());  // training keeps no logits
  EXPECT_LE(im.actions.abs().max().item<float>(), 1.0f);
  // s_0 is the start state itself; the states are the features, split.
  EXPECT_TRUE(torch::equal(states.deter[0], start.deter));
  EXPECT_TRUE(torch::equal(states.stoch[0], start.stoch));
  EXPECT_TRUE(torch::equal(world::feat(states), im.feats()));
  // Kept on request (the dump), s_0's are the start's.
  torch::manual_seed(1);
  const Imagination kept = ac->imagine(model, start, /*keep_logits=*/true);
  ASSERT_TRUE(kept.states().logit.defined());
  EXPECT_TRUE(torch::equal(kept.states().logit[0], start.logit));
}

TEST(ActorCritic, SlowCriticMovesTowardsTheCriticBeforeItsUpdate) {
  torch::manual_seed(2);
  world::WorldModel model(tiny_model());
  ActorCritic ac(tiny_behavior(model.feat_dim()));
  // Make the two critics differ so the EMA arithmetic is visible.
  {
    torch::NoGradGuard g;
    for (auto& p : ac->slow_critic->parameters()) p.zero_();
  }
  const auto critic_before = snapshot(ac->critic->parameters());
  ac->train(model, start_states(model, 2, 3));
  const auto slow = ac->slow_critic->parameters();
  for (size_t i = 0; i < slow.size(); ++i)
    EXPECT_TRUE(torch::allclose(slow[i], 0.02 * critic_before[i], 1e-6, 1e-7)) << i;
  EXPECT_EQ(ac->updates(), 1);
}

TEST(ActorCritic, TrainUpdatesOnlyActorAndCritic) {
  torch::manual_seed(3);
  world::WorldModel model(tiny_model());
  ActorCriticOptions o = tiny_behavior(model.feat_dim());
  ActorCritic ac(o);
  const auto wm_before = snapshot(model.trainable_parameters());
  const auto actor_before = snapshot(ac->actor->parameters());
  const auto critic_before = snapshot(ac->critic->parameters());
  const world::Metrics m = ac->train(model, start_states(model, 2, 3));
  EXPECT_FALSE(changed(wm_before, model.trainable_parameters()));
  for (const auto& p : model.trainable_parameters()) EXPECT_FALSE(p.grad().defined());
  EXPECT_TRUE(changed(actor_before, ac->actor->parameters()));
  EXPECT_TRUE(changed(critic_before, ac->critic->parameters()));
  for (const char* key : {"actor_loss", "value_loss", "actor_grad_norm", "value_grad_norm", "actor_entropy",
                          "ema_005", "ema_095", "return_scale", "target_mean", "imag_reward_mean"}) {
    ASSERT_TRUE(m.count(key)) << key;
    EXPECT_EQ(m.at(key).dim(), 0) << key;
    EXPECT_TRUE(std::isfinite(m.at(key).item<double>())) << key;
  }
  // The actor's gradient comes through the dynamics (the entropy term alone is tiny).
  EXPECT_GT(m.at("actor_grad_norm").item<double>(), 0.0);
  // Continue probabilities include the discount: c = 0.997 * sigmoid(.) < 0.997.
  EXPECT_LT(m.at("imag_cont_mean").item<double>(), 0.997);
}

// The update freezes the world model and the critic (requires_grad off, as the reference's
// RequiresGrad guards) only while it runs: afterwards every parameter that required a gradient
// still does, so the world model's next update trains it, and the slow critic's still do not.
TEST(ActorCritic, TrainLeavesEveryRequiresGradAsItWas) {
  torch::manual_seed(4);
  world::WorldModel model(tiny_model());
  ActorCritic ac(tiny_behavior(model.feat_dim()));
  auto flags = [](const torch::nn::Module& m) {
    std::vector<bool> f;
    for (const auto& p : m.parameters()) f.push_back(p.requires_grad());
    return f;
  };
  const auto wm = flags(model), actor = flags(*ac->actor), critic = flags(*ac->critic);
  ASSERT_GT(std::count(wm.begin(), wm.end(), true), 10);
  ASSERT_EQ(std::count(critic.begin(), critic.end(), false), 0);
  for (int i = 0; i < 2; ++i) ac->train(model, start_states(model, 2, 3));
  EXPECT_EQ(flags(model), wm);
  EXPECT_EQ(flags(*ac->actor), actor);
  EXPECT_EQ(flags(*ac->critic), critic);
  const auto slow = flags(*ac->slow_critic);
  EXPECT_EQ(std::count(slow.begin(), slow.end(), true), 0);
}

// train() runs the critic once on the imagined features, for the actor's returns and for its own
// loss (agent/actor_critic.cpp). Its gradients must be those of the spec's two forwards (§7.4,
// 7.7): the actor's through a critic that takes no gradient, the critic's from a second forward
// on detached features, neither reaching the other network. train() leaves each network's
// gradient in its .grad (the step does not clear it).
TEST(ActorCritic, GradientsAreThoseOfSeparateActorAndCriticForwards) {
  torch::manual_seed(5);
  world::WorldModel model(tiny_model());
  ActorCriticOptions o = tiny_behavior(model.feat_dim());
  o.actor.grad_clip = o.critic.grad_clip = 1e9;  // compare gradients as computed, unclipped
  ActorCritic ac(o), ref(o);
  {
    // The reward head and the critic start at zero output; give the returns and the critic's
    // logits (hence every gradient) values that differ per state.
    torch::NoGradGuard g;
    for (auto& p : model.reward->parameters()) p.add_(0.3 * torch::randn_like(p));
    for (auto& p : ac->critic->parameters()) p.add_(0.3 * torch::randn_like(p));
    for (auto& p : ac->slow_critic->parameters()) p.add_(0.3 * torch::randn_like(p));
  }
  hard_update(*ref, *ac);
  const world::State start = start_states(model, 2, 3);

  // The reference: the slow critic's EMA first (as train()), then the spec's computation.
  soft_update(*ref->slow_critic, *ref->critic, o.critic.slow_target_fraction);
  const auto model_params = model.trainable_parameters();
  for (auto& p : model_params) p.set_requires_grad(false);
  torch::manual_seed(6);
  const Imagination imag = ref->imagine(model, start.flatten_batch());
  const torch::Tensor feats = imag.feats();
  const torch::Tensor reward = model.predict_reward(feats);
  const torch::Tensor cont = o.behavior.discount * model.predict_cont(feats);
  for (auto& p : ref->critic->parameters()) p.set_requires_grad(false);
  const torch::Tensor value = ref->critic->dist(feats).mode();
  for (auto& p : ref->critic->parameters()) p.set_requires_grad(true);
  for (auto& p : model_params) p.set_requires_grad(true);
  const torch::Tensor returns = lambda_returns(reward, cont, value, o.behavior.lambda);
  const torch::Tensor weights = imagination_weights(cont).slice(0, 0, -1);
  const ReturnScale norm = ref->return_normalizer->update(returns);
  const torch::Tensor base = value.slice(0, 0, -1);
  const torch::Tensor advantage = (returns - norm.offset) / norm.scale - (base - norm.offset) / norm.scale;
  const torch::Tensor a_loss = actor_loss(advantage, imag.entropy.slice(0, 0, -1), weights, o.actor.entropy);
  const auto actor_grads = torch::autograd::grad({a_loss}, ref->actor->parameters());
  const torch::Tensor detached = feats.slice(0, 0, -1).detach();
  const torch::Tensor slow_mean = ref->slow_critic->dist(detached).mode().detach();
  const torch::Tensor v_loss = critic_loss(ref->critic->forward(detached), returns.detach(), slow_mean, weights);
  const auto critic_grads = torch::autograd::grad({v_loss}, ref->critic->parameters());

  torch::manual_seed(6);
  const world::Metrics m = ac->train(model, start);
  EXPECT_NEAR(m.at("actor_loss").item<double>(), a_loss.item<double>(), 1e-6 * std::abs(a_loss.item<double>()));
  EXPECT_NEAR(m.at("value_loss").item<double>(), v_loss.item<double>(), 1e-6 * std::abs(v_loss.item<double>()));
  const auto actor = ac->actor->parameters(), critic = ac->critic->parameters();
  for (size_t i = 0; i < actor.size(); ++i) {
    ASSERT_TRUE(actor[i].grad().defined()) << i;
    EXPECT_TRUE(torch::allclose(actor[i].grad(), actor_grads[i], 1e-5, 1e-8)) << "actor " << i;
  }
  for (size_t i = 0; i < critic.size(); ++i) {
    ASSERT_TRUE(critic[i].grad().defined()) << i;
    EXPECT_TRUE(torch::allclose(critic[i].grad(), critic_grads[i], 1e-5, 1e-8)) << "critic " << i;
  }
  // The first layer's weight takes a gradient: every layer of the critic is in play.
  EXPECT_GT(critic_grads[0].abs().max().item<double>(), 1e-6);
  for (const auto& p : model_params) EXPECT_FALSE(p.grad().defined());
}

TEST(ActorCritic, EntropyTermPushesStdUpWithoutRewards) {
  // Reward and critic heads start at zero output: the only actor signal is the entropy bonus,
  // whose gradient raises the std (the pre-activation s) of every action dim.
  torch::manual_seed(4);
  world::WorldModel model(tiny_model());
  ActorCriticOptions o = tiny_behavior(model.feat_dim());
  o.actor.entropy = 1.0;
  o.critic.lr = 0.0;
  ActorCritic ac(o);
  const world::State start = start_states(model, 2, 3);
  const torch::Tensor f = world::feat(start.flatten_batch()).detach();
  const double before = ac->actor->dist(f).stddev().mean().item<double>();
  for (int i = 0; i < 5; ++i) ac->train(model, start);
  EXPECT_GT(ac->actor->dist(f).stddev().mean().item<double>(), before);
}

}  // namespace
}  // namespace hrssm::agent
