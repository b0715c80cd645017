// Recurrent state-space model with discrete latents (docs/spec.md §3.3).
#pragma once

#include <torch/torch.h>

#include <utility>

#include "common/fields.h"
#include "nn/dist.h"
#include "nn/layers.h"
#include "world/gru.h"
#include "world/types.h"

namespace hrssm::world {

// The config's `rssm` block (fields named as its keys) and the sizes the world model gives.
struct RSSMOptions {
  int64_t stoch{};    // categorical variables
  int64_t classes{};  // classes per variable
  int64_t deter{};    // GRU state
  int64_t hidden{};   // width of img_in / img_out / obs_out
  double unimix{};    // uniform mix into the categoricals
  int64_t action_dim = 0;  // required
  int64_t embed_dim = 4096;
  bool learned_initial = true;  // deter0 = tanh(W); false: zeros
  RSSMOptions();  // configs/configs.yaml's values
  int64_t stoch_flat() const { return stoch * classes; }
  int64_t feat_dim() const { return stoch * classes + deter; }
};
void visit(fields::Visitor& v, RSSMOptions& o);

// The KL's two loss terms (the world model scales them by loss_scales dyn and rep).
struct KLLoss {
  torch::Tensor value;  // (...): unclipped KL(post || prior) per element
  torch::Tensor dyn;    // 0-dim: mean of max(KL(sg(post) || prior), free)
  torch::Tensor rep;    // 0-dim: mean of max(KL(post || sg(prior)), free)
};

class RSSMImpl : public torch::nn::Module {
 public:
  explicit RSSMImpl(const RSSMOptions& options);
  const RSSMOptions& options() const { return options_; }

  // Learned initial state for `batch` rows: deter = tanh(W), stoch = prior mode from it,
  // logit = 0. Recomputed on every call, so it follows the current W.
  State initial(int64_t batch);

  // Prior step: a <- a / max(1, |a|) (divisor detached), x = img_in(cat(flat z, a)),
  // h = GRU(x, deter), logits = ims_stat(img_out(h)); stoch sampled (or mode).
  State img_step(const State& prev, const torch::Tensor& action, bool sample = true);
  // The same for an action already scaled by scale_action (the imagination keeps the scaled
  // actions anyway).
  State img_step_scaled(const State& prev, const torch::Tensor& scaled_action, bool sample = true);

  // Filtering step. Rows with is_first get a zero action and the initial state (all fields)
  // before the prior step; the posterior sees cat(h, embed). Returns (post, prior).
  std::pair<State, State> obs_step(const State& prev, const torch::Tensor& action,
                                   const torch::Tensor& embed, const torch::Tensor& is_first,
                                   bool sample = true);

  // Runs obs_step over t = 0..T-1 from initial(B); embed (B, T, E), action (B, T, A),
  // is_first bool (B, T). Returns (post, prior) stacked to (B, T, ...).
  std::pair<State, State> observe(const torch::Tensor& embed, const torch::Tensor& action,
                                  const torch::Tensor& is_first, bool sample = true);

  // Non-recurrent pieces, usable on any number of rows (e.g. B*T at once):
  // posterior logits obs_stat(obs_out(cat(deter, embed))) and the state drawn from them.
  State posterior_from(const torch::Tensor& deter, const torch::Tensor& embed, bool sample = true);
  // prior logits ims_stat(img_out(deter)) and the state drawn from them.
  State prior_from_deter(const torch::Tensor& deter, bool sample = true);

  // The unimixed categorical of a state's logits (..., S, K); with_log_probs false for a draw,
  // which needs p only (nn::OneHotDist).
  nn::OneHotDist dist(const torch::Tensor& logit, bool with_log_probs = true) const;

  // rep = KL(post || sg(prior)), dyn = KL(sg(post) || prior), each clipped below at `free`
  // (model.kl_free) per element before the mean.
  KLLoss kl_loss(const State& post, const State& prior, double free) const;

  // Submodules (public: the HRSSM model reuses them for its batched raw branch).
  nn::Block img_in{nullptr};      // (S*K + A) -> hidden
  LayerNormGRUCell gru{nullptr};  // hidden -> deter
  nn::Block img_out{nullptr};     // deter -> hidden
  torch::nn::Linear ims_stat{nullptr};  // hidden -> S*K prior logits
  nn::Block obs_out{nullptr};     // (deter + embed) -> hidden
  torch::nn::Linear obs_stat{nullptr};  // hidden -> S*K posterior logits
  torch::Tensor W;                // (1, deter) learned initial state, zeros at init

 private:
  State draw(const torch::Tensor& flat_logits, const torch::Tensor& deter, bool sample) const;
  // img_in on cat(flat z, action) and the GRU: the new deter from the previous state and an
  // action already scaled by scale_action.
  torch::Tensor recurrent_step(const State& prev, const torch::Tensor& scaled_action);
  RSSMOptions options_;
};
TORCH_MODULE(RSSM);

// a / max(1, |a|) with the divisor detached.
torch::Tensor scale_action(const torch::Tensor& action);

}  // namespace hrssm::world
