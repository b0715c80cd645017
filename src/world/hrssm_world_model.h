// HRSSM world model (docs/spec.md §4, 5; paper "Hybrid RSSM"), and the ablations of
// hrssm_variant.h, as a world::WorldModel.
//
//   mask branch (online, with gradient, recurrent):
//     e^m = encoder(cube_mask(image)); (post, prior) = rssm.observe(e^m, a, is_first)
//   raw branch (EMA copies, no gradient, one batched pass over all B*T steps):
//     e = target_encoder(image)
//     post_raw_t  = target_rssm.posterior(h^m_t, e_t)               (deter = h^m_t)
//     prior_raw_t = target_rssm.img_step((z^raw_{t-1}, h^m_{t-1}), a_t)   (initial state at t=0
//                   and wherever is_first)
//   loss = KL(post, prior) + reward + continue (on the mask-branch posterior feature)
//        + mbr_scale * latent_reconstruction(P(feat_m), P_tgt(feat_raw))
//        + simsr_scale * bisimulation(feat_m, feat_raw, prior_feat_m, prior_feat_raw, reward)
//   after the Adam step: target <- 0.95 target + 0.05 online (encoder; RSSM + projection).
//   imagination starts from the raw-branch posterior (z^raw, h^m); acting uses the online
//   encoder and RSSM on unmasked frames.
#pragma once

#include <torch/torch.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "world/bisim.h"
#include "world/cube_mask.h"
#include "world/dreamer_world_model.h"
#include "world/ema.h"
#include "world/encoder.h"
#include "world/heads.h"
#include "world/hrssm_variant.h"
#include "world/rssm.h"
#include "world/world_model.h"

namespace hrssm::world {

struct HrssmWorldModelOptions {
  // Networks, optimiser and DreamerV3 loss scales: the baseline's options (decoder unused).
  DreamerWorldModelOptions base;
  HrssmVariant variant;
  CubeMaskOptions mask;          // image_size is taken from the encoder
  int64_t projection_dim = 32;   // dyn_cont_stoch_size
  double mbr_scale = 1.0;        // latent reconstruction weight
  double simsr_scale = 1.0;      // bisimulation weight
  double latent_eps = 1e-3;      // normalisation eps of the latent reconstruction
  BisimOptions bisim;            // discount 0.99 (simsr_discount) and the two corrections
  double encoder_tau = 0.05;
  double dynamics_tau = 0.05;
  uint64_t seed = 0;             // run seed: the masks draw from Rng(seed).fork("mask")

  // Paper sizes (docs/spec.md §1.1) with `action_dim`; small: narrow layers for tests.
  static HrssmWorldModelOptions paper(int64_t action_dim, const std::string& agent = "hrssm");
  static HrssmWorldModelOptions small(int64_t action_dim, int64_t image_size = 64,
                                      const std::string& agent = "hrssm");
};

// The raw (EMA) branch of one batch, (B, T, ...).
struct RawBranch {
  State post;   // stoch z^raw_t, deter h^m_t, logits of the target posterior
  State prev;   // the state each prior step starts from: (z^raw_{t-1}, h^m_{t-1}) or initial
  State prior;  // stoch zhat^raw_t, deter h'_t = GRU_tgt(img_in_tgt(z^raw_{t-1}, a_t), h^m_{t-1})
  torch::Tensor action;  // the action the prior steps saw: rescaled, zero at is_first
};

class HrssmWorldModel : public WorldModel {
 public:
  explicit HrssmWorldModel(HrssmWorldModelOptions options);

  TrainResult train_step(const Batch& batch) override;
  torch::Tensor embed(const torch::Tensor& image_uint8) override;
  RSSM dynamics() override { return rssm; }
  DiscHead reward_head() override { return reward; }
  BernoulliHead cont_head() override { return cont; }
  std::vector<torch::Tensor> trainable_parameters() override;
  std::map<std::string, int64_t> named_parameter_counts() const override;
  torch::Device device() const override { return options_.base.device; }
  std::vector<torch::optim::Optimizer*> optimizers() override { return {optimizer_.get()}; }
  // What the reward and continue heads read: the feature, or its l2-normalised form for
  // hrssm-normpred (imagination must feed the heads through this too).
  torch::Tensor head_input(const torch::Tensor& feat) override;
  // Parameter counts of the EMA copies (not trainable): target_encoder, target_rssm,
  // target_projection; empty without the EMA branch.
  std::map<std::string, int64_t> target_parameter_counts() const;

  // Everything one loss evaluation computes (the dump tool and the tests read it).
  struct Step {
    ModelInput input;
    torch::Tensor mask;          // (1 or B, T, H, W), 1 = masked; undefined without masking
    torch::Tensor image_online;  // what the online encoder saw (masked or not)
    torch::Tensor embed_online, embed_raw;
    State post, prior;           // mask branch
    std::optional<RawBranch> raw;
    torch::Tensor feat_online, prior_feat_online, feat_raw, prior_feat_raw;
    torch::Tensor proj_online, proj_raw;
    KLLoss kl;
    torch::Tensor reward_loss, cont_loss, mbr_loss, simsr_loss, model_loss;
    std::optional<BisimTerms> bisim;
    State start;                 // imagination start states, detached
    Metrics metrics;
  };
  // The loss on a preprocessed batch. `mask`: the cube to apply (undefined: draw one from the
  // mask stream when the variant masks).
  Step compute_loss(const ModelInput& input, torch::Tensor mask = {});
  // Backward, clip, Adam step, EMA update; adds model_grad_norm to step.metrics.
  void optimize(Step& step);

  // The raw branch from the mask branch's posterior (its deter is h^m) and the EMA encoder's
  // embeddings, all time steps in one batched pass, without gradient.
  RawBranch raw_branch(const State& post, const torch::Tensor& embed_raw, const torch::Tensor& action,
                       const torch::Tensor& is_first, bool sample = true);
  // target <- (1 - tau) target + tau online for the encoder and the RSSM + projection.
  void update_targets();

  const HrssmWorldModelOptions& options() const { return options_; }
  CubeMaskGenerator& mask_generator() { return *mask_; }
  Rng* host_rng() override { return mask_ ? &mask_->rng() : nullptr; }
  torch::optim::Adam& optimizer() { return *optimizer_; }

  ConvEncoder encoder{nullptr};
  RSSM rssm{nullptr};
  torch::nn::Linear projection{nullptr};  // P: feat -> projection_dim, no bias (in the RSSM's EMA)
  DiscHead reward{nullptr};
  BernoulliHead cont{nullptr};
  ConvEncoder target_encoder{nullptr};    // nullptr without the EMA branch
  RSSM target_rssm{nullptr};
  torch::nn::Linear target_projection{nullptr};

 private:
  void build_targets();
  torch::Tensor similarity_loss(Step& step);
  void fill_metrics(Step& step) const;

  HrssmWorldModelOptions options_;
  std::unique_ptr<CubeMaskGenerator> mask_;
  std::unique_ptr<EmaTarget> encoder_ema_, rssm_ema_, projection_ema_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
};

// The factory the agent calls for every name in hrssm_agent_names(): applies the variant of
// `agent` to `options` (the options' own variant is replaced) and builds the model.
std::unique_ptr<WorldModel> make_hrssm_world_model(const std::string& agent, HrssmWorldModelOptions options);

}  // namespace hrssm::world
