// The world model of every agent (docs/spec.md §3-6): DreamerV3's and HRSSM's are one class;
// the agent's Variant (variant.h) says which optional parts exist.
//
//   always: encoder, RSSM, reward and continue heads, one Adam optimiser, KL
//   image term (dreamerv3): decoder, image MSE on the posterior feature
//   masking (hrssm): the online encoder sees cube-masked frames
//   EMA raw branch (hrssm): target encoder + RSSM on unmasked frames, one batched pass
//     e = target_encoder(image)
//     post_raw_t  = target_rssm.posterior(h^m_t, e_t)                  (deter = h^m_t)
//     prior_raw_t = target_rssm.img_step((z^raw_{t-1}, h^m_{t-1}), a_t)  (initial state at t=0
//                   and wherever is_first)
//   latent reconstruction (mbr): projection P, loss_scales.mbr * L(P(feat_m), P_tgt(feat_raw))
//   bisimulation (simsr): loss_scales.simsr * bisim(feat_m, feat_raw, prior_feat_m, prior_feat_raw, r)
//
// The loss is DreamerV3's WorldModel.loss: named terms and one map of scales with the same
// names, summed as scale * term in the order dyn, rep, image, reward, cont, mbr, simsr. An
// optional term (image, mbr, simsr) whose scale is 0 is not built. After the
// Adam step the EMA targets move: target <- (1 - tau) target + tau online. Imagination starts
// from the raw-branch posterior (z^raw, h^m) when there is one, else from the posterior; acting
// uses the online encoder and RSSM on unmasked frames.
#pragma once

#include <torch/torch.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/config.h"
#include "common/rng.h"
#include "dist/grad_sync.h"
#include "nn/autocast.h"
#include "nn/grad_scaler.h"
#include "world/bisim.h"
#include "world/cube_mask.h"
#include "world/decoder.h"
#include "world/ema.h"
#include "world/encoder.h"
#include "world/heads.h"
#include "world/rssm.h"
#include "world/types.h"
#include "world/variant.h"

namespace hrssm::world {

// 0-dim detached tensors on the model's device; call .item() only when logging.
using Metrics = std::map<std::string, torch::Tensor>;

// The world model's loss terms, in summation order: the KL's dyn and rep, image (decoder),
// reward, cont, mbr (latent reconstruction), simsr (bisimulation).
const std::vector<std::string>& loss_term_names();

// Loss term name -> scale; model_loss = sum over the built terms of scale * term.
using LossScales = std::map<std::string, double>;
// The `loss_scales` block of a config, one entry per key (world_config.cpp).
LossScales read_loss_scales(const Config& config);

struct WorldModelOptions {
  Variant variant;  // from the agent name: structural switches and optional terms

  // Networks; the sizes one part takes from another (embed_dim, feat_dim, heads.in, decoder
  // geometry, mask image size) are filled by the model.
  EncoderOptions encoder;
  RSSMOptions rssm;
  DecoderOptions decoder;
  HeadOptions heads;             // reward and continue heads
  int64_t projection_dim{};      // the reference's dyn_cont_stoch_size
  CubeMaskOptions mask;

  // Loss terms: one scale per name of loss_term_names(), the KL's two terms included.
  double kl_free{};
  LossScales loss_scales;        // the loss_scales block (one entry per key, not a field table)
  double latent_eps = 1e-3;      // normalisation eps of the latent reconstruction
  BisimOptions bisim;            // simsr_discount and the two corrections
  // Heads whose loss gradient reaches the representation (decoder, reward, cont); the others
  // read a detached feature.
  std::vector<std::string> grad_heads;

  // Optimiser, precision, EMA rates.
  double lr{};
  double eps{};
  double grad_clip{};
  double weight_decay{};         // Adam's (L2 added to the gradient)
  std::string precision;  // 32, 16 or bf16 (nn/autocast.h; CUDA only)
  double encoder_tau{};
  double dynamics_tau{};
  uint64_t seed = 0;             // run seed: the masks draw from Rng(seed).fork("mask")
  torch::Device device = torch::kCPU;
  // configs/configs.yaml's values (world_config.cpp), encoder.image_size from env.size; the
  // sizes one part takes from another are filled by the model.
  WorldModelOptions();

  // Paper size (docs/spec.md §1.1): 64x64 images, depth 32, 32x32 latents, deter/hidden/units
  // 512. small: the same structure with narrow layers, for tests and quick runs.
  static WorldModelOptions paper(int64_t action_dim, const std::string& agent = "dreamerv3");
  static WorldModelOptions small(int64_t action_dim, int64_t image_size = 64,
                                 const std::string& agent = "dreamerv3");
};

// The raw (EMA) branch of one batch, (B, T, ...).
struct RawBranch {
  State post;   // stoch z^raw_t, deter h^m_t, logits of the target posterior
  State prev;   // the state each prior step starts from: (z^raw_{t-1}, h^m_{t-1}) or initial
  State prior;  // stoch zhat^raw_t, deter h'_t = GRU_tgt(img_in_tgt(z^raw_{t-1}, a_t), h^m_{t-1})
  torch::Tensor action;  // the action the prior steps saw: rescaled, zero at is_first
};

// One named loss term: model_loss = sum of loss_scales[name] * value.
struct LossTerm {
  std::string name;     // one of loss_term_names()
  torch::Tensor value;  // 0-dim, unscaled, differentiable
};

// Everything one loss evaluation computes. Parts a variant does not have stay undefined.
struct Step {
  ModelInput input;
  torch::Tensor mask;          // (1 or B, T, H, W), 1 = masked
  torch::Tensor image_online;  // what the online encoder saw (masked or not)
  torch::Tensor embed_online, embed_raw;
  State post, prior;           // online branch
  std::optional<RawBranch> raw;
  torch::Tensor feat_online, prior_feat_online, feat_raw, prior_feat_raw;
  torch::Tensor proj_online, proj_raw;
  KLLoss kl;
  std::optional<BisimTerms> bisim;
  std::vector<LossTerm> terms;  // in summation order
  torch::Tensor model_loss;
  State start;                  // imagination start states, detached
  Metrics metrics;

  // The unscaled term `name`, undefined when the model did not build it.
  torch::Tensor loss(const std::string& name) const;
  // The intermediates by the names `hrssm debug dump-step` writes (mask, wm/...).
  std::map<std::string, torch::Tensor> arrays() const;
};

struct TrainResult {
  State start;      // detached (B, T, ...) imagination start states
  Metrics metrics;  // model_loss, model_grad_norm, kl, <term>_loss (dyn_loss, rep_loss, ...), ...
  // Empty when the update was applied. Otherwise the loss or gradient was NaN or Inf and the
  // step was skipped (parameters, optimiser and EMA targets untouched): the names of the
  // non-finite loss terms, or "gradient" when only the gradient was.
  std::vector<std::string> nonfinite;
};

class WorldModel : public torch::nn::Module {
 public:
  explicit WorldModel(WorldModelOptions options);

  // One optimiser step on a replay batch (moved to device() inside).
  TrainResult train_step(const Batch& batch);
  // The loss on a preprocessed batch. `mask`: the cube to apply (undefined: draw one from the
  // mask stream when the variant masks).
  Step compute_loss(const ModelInput& input, torch::Tensor mask = {});
  // Backward, clip, Adam step, EMA update; adds model_grad_norm to step.metrics. When the loss
  // or the gradient norm is NaN or Inf, nothing is updated and the names of the non-finite loss
  // terms (or "gradient") are returned; empty when the step was applied.
  std::vector<std::string> optimize(Step& step);

  // Acting path: the online encoder on unmasked uint8 images (..., H, W, 3) -> (..., E).
  torch::Tensor embed(const torch::Tensor& image_uint8);
  // The same encoder's last conv feature map of images (N, H, W, 3) -> (N, C, h, w); embed() of
  // them is its flatten(1). What Grad-CAM reads to show where the acting encoder looks.
  torch::Tensor embed_feature_map(const torch::Tensor& image_uint8);
  // One acting step: online obs_step on an embedding (all tensors on device()).
  std::pair<State, State> obs_step(const State& prev, const torch::Tensor& action,
                                   const torch::Tensor& embed, const torch::Tensor& is_first,
                                   bool sample = true) {
    return rssm->obs_step(prev, action, embed, is_first, sample);
  }
  State initial(int64_t batch) { return rssm->initial(batch); }
  int64_t feat_dim() const { return options_.rssm.feat_dim(); }
  int64_t action_dim() const { return options_.rssm.action_dim; }

  // What the reward and continue heads predict for features (...): the reward head's mode and
  // the probability of continuing, both (...). They read head_input(feat).
  torch::Tensor predict_reward(const torch::Tensor& feat);
  torch::Tensor predict_cont(const torch::Tensor& feat);
  // The feature itself, or its l2-normalised form for hrssm-normpred.
  torch::Tensor head_input(const torch::Tensor& feat) const;

  // The raw branch from the online posterior (its deter is h^m) and the EMA encoder's
  // embeddings, all time steps in one batched pass, without gradient.
  RawBranch raw_branch(const State& post, const torch::Tensor& embed_raw, const torch::Tensor& action,
                       const torch::Tensor& is_first, bool sample = true);
  // target <- (1 - tau) target + tau online for the encoder and the RSSM + projection.
  void update_targets();

  // Parameters updated by the optimiser (no EMA targets), and their counts per component
  // (encoder, rssm, decoder, reward, cont, projection: those the variant has).
  std::vector<torch::Tensor> trainable_parameters();
  std::map<std::string, int64_t> named_parameter_counts() const;
  // Parameter counts of the EMA copies: target_encoder, target_rssm, target_projection.
  std::map<std::string, int64_t> target_parameter_counts() const;

  torch::Device device() const { return options_.device; }
  // Callers run forward passes under nn::Autocast(precision()).
  nn::Precision precision() const { return precision_; }
  // The loss scale of the model's optimiser (enabled with precision 16 only).
  nn::GradScaler& grad_scaler() { return scaler_; }
  const WorldModelOptions& options() const { return options_; }
  torch::optim::Adam& optimizer() { return *optimizer_; }
  // The mask stream, for checkpoints (nullptr without masking).
  CubeMaskGenerator* mask_generator() { return mask_.get(); }
  Rng* host_rng() { return mask_ ? &mask_->rng() : nullptr; }
  // Data-parallel training (dist/group.h): optimize() averages the gradient over the ranks of
  // `group` between backward and clipping, in buckets of bucket_bytes. nullptr (the default,
  // world size 1) = no collective at all.
  void set_gradient_sync(dist::Group* group, int64_t bucket_bytes);

  ConvEncoder encoder{nullptr};
  RSSM rssm{nullptr};
  ConvDecoder decoder{nullptr};           // nullptr without the image term
  DiscHead reward{nullptr};
  BernoulliHead cont{nullptr};
  torch::nn::Linear projection{nullptr};  // P: feat -> projection_dim, no bias; nullptr without mbr
  ConvEncoder target_encoder{nullptr};    // nullptr without the EMA branch
  RSSM target_rssm{nullptr};
  torch::nn::Linear target_projection{nullptr};

 private:
  void build_targets();
  void observe(Step& step);
  void add_head_terms(Step& step);
  void add_raw_branch(Step& step);
  void add_latent_reconstruction(Step& step);
  torch::Tensor similarity_loss(Step& step) const;
  // Appends a group of terms built together and adds loss_scales[name] * value of each to
  // model_loss, in order, right after the group is built (compute_loss says why).
  void add_terms(Step& step, std::vector<LossTerm> group) const;
  double scale(const std::string& term) const;
  void fill_metrics(Step& step) const;
  bool has_term(const std::string& name) const;
  bool reaches_representation(const std::string& head) const;

  WorldModelOptions options_;
  nn::Precision precision_;
  nn::GradScaler scaler_;
  std::unique_ptr<CubeMaskGenerator> mask_;
  std::unique_ptr<EmaTarget> encoder_ema_, rssm_ema_, projection_ema_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::unique_ptr<dist::GradAverager> grad_sync_;
};

}  // namespace hrssm::world
