#include "world/rssm.h"

#include <mutex>
#include <optional>
#include <vector>

#include "common/error.h"
#include "nn/generator.h"
#include "nn/init.h"
#include "nn/matmul.h"

namespace hrssm::world {

void visit(fields::Visitor& v, RSSMOptions& o) {
  v.block("rssm");
  HRSSM_FIELD(v, o, deter);
  HRSSM_FIELD(v, o, hidden);
  HRSSM_FIELD(v, o, stoch);
  HRSSM_FIELD(v, o, classes);
  HRSSM_FIELD(v, o, unimix);
}

RSSMOptions::RSSMOptions() { fields::load_defaults(*this); }

torch::Tensor scale_action(const torch::Tensor& action) {
  return action / torch::clamp_min(action.abs(), 1.0).detach();
}

RSSMImpl::RSSMImpl(const RSSMOptions& options) : options_(options) {
  if (options.action_dim <= 0) throw UsageError("RSSM: action_dim must be positive");
  if (options.stoch <= 0 || options.classes <= 0 || options.deter <= 0 || options.hidden <= 0 ||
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

nn::OneHotDist RSSMImpl::dist(const torch::Tensor& logit, bool with_log_probs) const {
  return nn::OneHotDist(logit, options_.unimix, with_log_probs);
}

State RSSMImpl::draw(const torch::Tensor& flat_logits, const torch::Tensor& deter, bool sample) const {
  std::vector<int64_t> shape(flat_logits.sizes().begin(), flat_logits.sizes().end() - 1);
  shape.push_back(options_.stoch);
  shape.push_back(options_.classes);
  torch::Tensor logit = flat_logits.reshape(shape);
  // A sample needs p only; the mode is the argmax of log p (kept: log p's ties decide it).
  const nn::OneHotDist d = dist(logit, /*with_log_probs=*/!sample);
  return State{sample ? d.sample() : d.mode(), deter, logit};
}

State RSSMImpl::initial(int64_t batch) {
  // One row is computed and broadcast: every row of the initial state is identical.
  State s;
  s.logit = torch::zeros({batch, options_.stoch, options_.classes}, W.options());
  if (!options_.learned_initial) {  // "zeros" initial: every field zero
    s.deter = torch::zeros({batch, options_.deter}, W.options());
    s.stoch = torch::zeros_like(s.logit);
    return s;
  }
  const torch::Tensor deter = torch::tanh(W);
  const State one = prior_from_deter(deter, /*sample=*/false);
  s.deter = deter.expand({batch, options_.deter});
  s.stoch = one.stoch.expand({batch, options_.stoch, options_.classes});
  return s;
}

State RSSMImpl::prior_from_deter(const torch::Tensor& deter, bool sample) {
  return draw(nn::linear(ims_stat, img_out(deter)), deter, sample);
}

namespace {

// img_in's Block and the GRU cell with their linear layers' products taken by the given
// functions: the modules' own for img_step, the observe loop's nn::StepLinear for observe. The
// rest of each is the module's own (Block::activate, LayerNormGRUCell::gates).
template <class ImgInProduct, class GruProduct>
torch::Tensor recurrent_step_with(RSSMImpl& m, const State& prev, const torch::Tensor& scaled_action,
                                  const ImgInProduct& img_in_product, const GruProduct& gru_product) {
  const torch::Tensor x = m.img_in->activate(img_in_product(torch::cat({prev.stoch.flatten(-2, -1), scaled_action}, -1)));
  return m.gru->gates(gru_product(torch::cat({x, prev.deter}, -1)), prev.deter);
}

}  // namespace

torch::Tensor RSSMImpl::recurrent_step(const State& prev, const torch::Tensor& scaled_action) {
  return recurrent_step_with(
      *this, prev, scaled_action, [&](const torch::Tensor& x) { return nn::linear(img_in->linear, x); },
      [&](const torch::Tensor& x) { return nn::linear(gru->linear, x); });
}

State RSSMImpl::img_step(const State& prev, const torch::Tensor& action, bool sample) {
  return img_step_scaled(prev, scale_action(action), sample);
}

State RSSMImpl::img_step_scaled(const State& prev, const torch::Tensor& scaled_action, bool sample) {
  return prior_from_deter(recurrent_step(prev, scaled_action), sample);
}

State RSSMImpl::posterior_from(const torch::Tensor& deter, const torch::Tensor& embed, bool sample) {
  return draw(nn::linear(obs_stat, obs_out(torch::cat({deter, embed}, -1))), deter, sample);
}

namespace {

// The observe loop's four per-step products (nn::StepLinear: each weight's gradient is one
// product over all steps' rows). obs_out's Linear on cat(deter, embed) is W_deter @ deter +
// W_embed @ embed; the embed half is computed for all steps at once before the loop, and the
// deter half is cut from the weight once, not once per step: the backward of each cut builds a
// zero tensor of the whole weight and adds it in, once per step of the loop.
struct LoopProducts {
  LoopProducts(RSSMImpl& m, int64_t deter)
      : img_in(m.img_in->linear->weight),
        gru(m.gru->linear->weight),
        obs_deter(m.obs_out->linear->weight.narrow(1, 0, deter)),
        obs_stat(m.obs_stat->weight, m.obs_stat->bias) {}
  nn::StepLinear img_in, gru, obs_deter, obs_stat;
};

// The posterior's logits from the new deter and this step's projected embed: the rest of
// obs_out's Block (Block::activate), then obs_stat.
torch::Tensor posterior_logits(RSSMImpl& m, const LoopProducts& p, const torch::Tensor& deter,
                               const torch::Tensor& embed_proj) {
  return p.obs_stat(m.obs_out->activate(p.obs_deter(deter) + embed_proj));
}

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

// Which steps of a (B, T) is_first mask reset no row and which reset every row: one copy to the
// host for the whole sequence (on a GPU one sync per observe, not one per step).
struct StepResets {
  std::vector<bool> none, all;
};

StepResets step_resets(const torch::Tensor& first) {
  const torch::Tensor f = first.to(torch::kBool);
  const torch::Tensor flags = torch::stack({f.any(0), f.all(0)}).to(torch::kCPU);
  const auto acc = flags.accessor<bool, 2>();
  StepResets r;
  for (int64_t t = 0; t < flags.size(1); ++t) {
    r.none.push_back(!acc[0][t]);
    r.all.push_back(acc[1][t]);
  }
  return r;
}

// The prior's samples in observe, drawn after its loop but each from a copy of the generator taken
// where the loop would have drawn it (the reference's order per step: prior, then posterior), so
// every sample and the generator's final position are those of drawing inside the loop. The
// shared generator only moves forward: a thread drawing from it meanwhile is not rewound.
class DeferredSamples {
 public:
  DeferredSamples(const torch::Device& device, int64_t rows, int64_t classes)
      : gen_(nn::default_generator(device)),
        placeholder_(torch::full({rows, classes}, 1.0 / static_cast<double>(classes), torch::TensorOptions().device(device))) {}

  // This step's draw: copies the generator as it is now, then moves it past a draw of the same
  // size (what torch::multinomial takes from a generator depends only on the sizes).
  void skip_draw() {
    {
      std::lock_guard<std::mutex> lock(gen_.mutex());
      positions_.push_back(gen_.clone());
    }
    torch::multinomial(placeholder_, 1, /*replacement=*/true);
  }

  // One-hot samples of probs (B, T, S, K), step t drawn from copy t, with the gradient of probs
  // (as nn::OneHotDist::sample).
  torch::Tensor sample(const torch::Tensor& probs) {
    const int64_t classes = probs.size(-1);
    const torch::Tensor p = probs.detach();
    std::vector<torch::Tensor> index;
    index.reserve(positions_.size());
    for (size_t t = 0; t < positions_.size(); ++t) {
      const torch::Tensor step = p.select(1, static_cast<int64_t>(t));
      const torch::Tensor rows = nn::checked_for_sampling(step.reshape({-1, classes}));  // NaN: diverged (nn/dist.h)
      index.push_back(torch::multinomial(rows, 1, /*replacement=*/true, positions_[t])
                          .view(step.sizes().slice(0, step.dim() - 1)));
    }
    return nn::straight_through_one_hot(torch::stack(index, 1), probs);
  }

 private:
  at::Generator gen_;
  torch::Tensor placeholder_;
  std::vector<at::Generator> positions_;
};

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
  const State init = initial(batch);
  const StepResets resets = step_resets(first);

  std::vector<State> posts;
  posts.reserve(steps);
  const LoopProducts products(*this, options_.deter);
  std::optional<DeferredSamples> prior_samples;
  if (sample) prior_samples.emplace(embed.device(), batch * options_.stoch, options_.classes);
  State prev = init;
  for (int64_t t = 0; t < steps; ++t) {
    // Skipping the blend where no row, or every row, starts is exact: v * 1 + i * 0 = v and
    // v * 0 + i * 1 = i, and so are their gradients.
    const State start = resets.none[t] ? prev : resets.all[t] ? init : reset_rows(prev, init, first.select(1, t));
    const torch::Tensor h = recurrent_step_with(*this, start, actions.select(1, t), products.img_in, products.gru);
    if (sample) prior_samples->skip_draw();  // the prior's logits follow after the loop
    prev = draw(posterior_logits(*this, products, h, embed_proj.select(1, t)), h, sample);
    posts.push_back(prev);
  }
  State post = State::stack(posts, 1);
  // The prior's head, img_out and ims_stat, needs nothing the recurrence needs: it runs once on
  // all B*T rows after the loop instead of once per step on B rows.
  const torch::Tensor prior_logits = nn::linear(ims_stat, img_out(post.deter));
  if (!sample) return {std::move(post), draw(prior_logits, post.deter, /*sample=*/false)};
  const torch::Tensor logit = prior_logits.view({batch, steps, options_.stoch, options_.classes});
  State prior{prior_samples->sample(dist(logit, /*with_log_probs=*/false).probs()), post.deter, logit};
  return {std::move(post), std::move(prior)};
}

KLLoss RSSMImpl::kl_loss(const State& post, const State& prior, double free) const {
  const nn::OneHotDist post_dist = dist(post.logit);
  const nn::OneHotDist prior_dist = dist(prior.logit);
  const nn::OneHotDist post_sg = dist(post.logit.detach());
  const nn::OneHotDist prior_sg = dist(prior.logit.detach());
  KLLoss out;
  out.value = nn::kl_divergence(post_dist, prior_sg);
  out.rep = torch::clamp_min(out.value, free).mean();
  out.dyn = torch::clamp_min(nn::kl_divergence(post_sg, prior_dist), free).mean();
  return out;
}

}  // namespace hrssm::world
