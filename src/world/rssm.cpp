#include "world/rssm.h"

#include "common/error.h"
#include "nn/init.h"
#include "nn/matmul.h"
#include "nn/norm.h"

namespace hrssm::world {

torch::Tensor scale_action(const torch::Tensor& action) {
  return action / torch::clamp_min(action.abs(), 1.0).detach();
}

RSSMImpl::RSSMImpl(const RSSMOptions& options) : options_(options) {
  if (options.action_dim <= 0) throw UsageError("RSSM: action_dim must be positive");
  if (options.stoch <= 0 || options.discrete <= 0 || options.deter <= 0 || options.hidden <= 0 ||
      options.embed_dim <= 0)
    throw UsageError("RSSM: all sizes must be positive");
  const int64_t flat = options.stoch_flat();
  img_in = register_module("img_in", nn::Block(flat + options.action_dim, options.hidden));
  gru = register_module("gru", LayerNormGRUCell(options.hidden, options.deter));
  img_out = register_module("img_out", nn::Block(options.deter, options.hidden));
  ims_stat = register_module("ims_stat", torch::nn::Linear(options.hidden, flat));
  obs_out = register_module("obs_out", nn::Block(options.deter + options.embed_dim, options.hidden));
  obs_stat = register_module("obs_stat", torch::nn::Linear(options.hidden, flat));
  nn::trunc_normal_init_linear(ims_stat);
  nn::trunc_normal_init_linear(obs_stat);
  W = register_parameter("W", torch::zeros({1, options.deter}), options.learned_initial);
}

nn::OneHotDist RSSMImpl::dist(const torch::Tensor& logit) const {
  return nn::OneHotDist(logit, options_.unimix);
}

State RSSMImpl::draw(const torch::Tensor& flat_logits, const torch::Tensor& deter, bool sample) const {
  std::vector<int64_t> shape(flat_logits.sizes().begin(), flat_logits.sizes().end() - 1);
  shape.push_back(options_.stoch);
  shape.push_back(options_.discrete);
  torch::Tensor logit = flat_logits.reshape(shape);
  const nn::OneHotDist d = dist(logit);
  return State{sample ? d.sample() : d.mode(), deter, logit};
}

State RSSMImpl::initial(int64_t batch) {
  // One row is computed and broadcast: every row of the initial state is identical.
  State s;
  s.logit = torch::zeros({batch, options_.stoch, options_.discrete}, W.options());
  if (!options_.learned_initial) {  // "zeros" initial: every field zero
    s.deter = torch::zeros({batch, options_.deter}, W.options());
    s.stoch = torch::zeros_like(s.logit);
    return s;
  }
  const torch::Tensor deter = torch::tanh(W);
  const State one = prior_from_deter(deter, /*sample=*/false);
  s.deter = deter.expand({batch, options_.deter});
  s.stoch = one.stoch.expand({batch, options_.stoch, options_.discrete});
  return s;
}

State RSSMImpl::prior_from_deter(const torch::Tensor& deter, bool sample) {
  return draw(nn::linear(ims_stat, img_out(deter)), deter, sample);
}

State RSSMImpl::img_step(const State& prev, const torch::Tensor& action, bool sample) {
  const torch::Tensor a = scale_action(action);
  const torch::Tensor x = img_in(torch::cat({prev.stoch.flatten(-2, -1), a}, -1));
  const torch::Tensor h = gru(x, prev.deter);
  return prior_from_deter(h, sample);
}

State RSSMImpl::posterior_from(const torch::Tensor& deter, const torch::Tensor& embed, bool sample) {
  return draw(nn::linear(obs_stat, obs_out(torch::cat({deter, embed}, -1))), deter, sample);
}

State RSSMImpl::posterior_from_projected(const torch::Tensor& deter, const torch::Tensor& w_deter,
                                         const torch::Tensor& embed_proj, bool sample) {
  // obs_out's Linear on cat(deter, embed) = W_deter @ deter + W_embed @ embed; the embed
  // half was computed for all time steps at once.
  const torch::Tensor pre = nn::linear_wt(deter, w_deter) + embed_proj;
  // The rest of obs_out's Block: its LayerNorm + SiLU, through the same (fused) op as Block::forward.
  const torch::Tensor y = nn::layer_norm_silu(pre, obs_out->norm->weight, obs_out->norm->bias, obs_out->norm->options.eps());
  return draw(nn::linear(obs_stat, y), deter, sample);
}

namespace {

// Rows with is_first take the initial state; arithmetic blending keeps it free of host syncs.
State reset_rows(const State& prev, const State& init, const torch::Tensor& first) {
  auto blend = [&](const torch::Tensor& v, const torch::Tensor& i) {
    std::vector<int64_t> shape(v.dim(), 1);
    shape[0] = first.size(0);
    const torch::Tensor f = first.view(shape);
    return v * (1.0 - f) + i * f;
  };
  return State{blend(prev.stoch, init.stoch), blend(prev.deter, init.deter),
               blend(prev.logit, init.logit)};
}

}  // namespace

std::pair<State, State> RSSMImpl::obs_step(const State& prev, const torch::Tensor& action,
                                           const torch::Tensor& embed, const torch::Tensor& is_first,
                                           bool sample) {
  const torch::Tensor first = is_first.to(action.scalar_type());
  const torch::Tensor a = scale_action(action) * (1.0 - first.unsqueeze(-1));
  // Acting steps mostly have no row that starts; the initial state and the blend are skipped
  // then (v * (1 - 0) + i * 0 == v: skipping is exact). One host sync, as the caller's own copy
  // of the action back to the env needs anyway.
  const State start = first.any().item<bool>() ? reset_rows(prev, initial(first.size(0)), first) : prev;
  State prior = img_step(start, a, sample);
  State post = posterior_from(prior.deter, embed, sample);
  return {std::move(post), std::move(prior)};
}

std::pair<State, State> RSSMImpl::observe(const torch::Tensor& embed, const torch::Tensor& action,
                                          const torch::Tensor& is_first, bool sample) {
  const int64_t batch = embed.size(0);
  const int64_t steps = embed.size(1);
  // Time-parallel work first: action scaling, is_first masks, the embed half of obs_out.
  // Step 0 always starts from the initial state with a zero action (the reference starts
  // observe from "no previous state"), whatever is_first[:, 0] says.
  const torch::Tensor first = torch::cat(
      {torch::ones({batch, 1}, action.options()),
       is_first.slice(1, 1).to(action.scalar_type())}, 1);
  const torch::Tensor actions = scale_action(action) * (1.0 - first.unsqueeze(-1));
  const torch::Tensor w_embed = obs_out->linear->weight.narrow(1, options_.deter, options_.embed_dim);
  const torch::Tensor embed_proj = nn::linear_wt(embed, w_embed);
  // The deter half is cut from the weight once, not once per step: the backward of each cut
  // builds a zero tensor of the whole weight and adds it in (32 steps of the small preset:
  // 77 of 560 ms of a training step, bench_train_step with BENCH_TRACE). The gradient is the
  // same sum in the same order; only zeros are no longer added.
  const torch::Tensor w_deter = obs_out->linear->weight.narrow(1, 0, options_.deter);
  const State init = initial(batch);

  std::vector<State> posts, priors;
  posts.reserve(steps);
  priors.reserve(steps);
  State prev = init;
  for (int64_t t = 0; t < steps; ++t) {
    const State start = reset_rows(prev, init, first.select(1, t));
    State prior = img_step(start, actions.select(1, t), sample);
    State post = posterior_from_projected(prior.deter, w_deter, embed_proj.select(1, t), sample);
    prev = post;
    posts.push_back(std::move(post));
    priors.push_back(std::move(prior));
  }
  return {State::stack(posts, 1), State::stack(priors, 1)};
}

KLLoss RSSMImpl::kl_loss(const State& post, const State& prior, double free, double dyn_scale,
                         double rep_scale) const {
  const nn::OneHotDist post_dist = dist(post.logit);
  const nn::OneHotDist prior_dist = dist(prior.logit);
  const nn::OneHotDist post_sg = dist(post.logit.detach());
  const nn::OneHotDist prior_sg = dist(prior.logit.detach());
  KLLoss out;
  out.value = nn::kl_divergence(post_dist, prior_sg);
  out.rep = torch::clamp_min(out.value, free).mean();
  out.dyn = torch::clamp_min(nn::kl_divergence(post_sg, prior_dist), free).mean();
  out.loss = dyn_scale * out.dyn + rep_scale * out.rep;
  return out;
}

}  // namespace hrssm::world
