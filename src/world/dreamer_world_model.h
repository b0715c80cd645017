// DreamerV3 baseline world model (docs/spec.md §6, upstream dreamerv3-torch 49d12ba):
// encoder, RSSM, decoder, reward and continue heads, one Adam optimiser.
#pragma once

#include <torch/torch.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "world/decoder.h"
#include "world/encoder.h"
#include "world/heads.h"
#include "world/rssm.h"
#include "world/world_model.h"

namespace hrssm::world {

struct DreamerWorldModelOptions {
  EncoderOptions encoder;
  RSSMOptions rssm;          // rssm.embed_dim is taken from the encoder
  DecoderOptions decoder;    // decoder.feat_dim is taken from the RSSM
  HeadOptions heads;         // heads.in is taken from the RSSM (units 512, layers 2)
  double lr = 1e-4;
  double eps = 1e-8;
  double grad_clip = 1000.0;
  double kl_free = 1.0;
  double dyn_scale = 0.5;
  double rep_scale = 0.1;
  double image_scale = 1.0;
  double reward_scale = 1.0;
  double cont_scale = 1.0;
  torch::Device device = torch::kCPU;

  // Paper size (docs/spec.md §1.1): 64x64 images, depth 32, 32x32 latents, deter/hidden/units 512.
  static DreamerWorldModelOptions paper(int64_t action_dim);
  // A small model for tests and quick runs (same structure, narrow layers).
  static DreamerWorldModelOptions small(int64_t action_dim, int64_t image_size = 64);
};

class DreamerWorldModel : public WorldModel {
 public:
  explicit DreamerWorldModel(DreamerWorldModelOptions options);

  // preprocess, observe, KL, image MSE, reward/cont NLL, one clipped Adam step.
  TrainResult train_step(const Batch& batch) override;
  torch::Tensor embed(const torch::Tensor& image_uint8) override;
  RSSM dynamics() override { return rssm; }
  DiscHead reward_head() override { return reward; }
  BernoulliHead cont_head() override { return cont; }
  std::vector<torch::Tensor> trainable_parameters() override;
  std::map<std::string, int64_t> named_parameter_counts() const override;
  torch::Device device() const override { return options_.device; }
  std::vector<torch::optim::Optimizer*> optimizers() override { return {optimizer_.get()}; }
  const DreamerWorldModelOptions& options() const { return options_; }

  // The loss of train_step without the optimiser step (for tests and diagnostics).
  struct LossTerms {
    torch::Tensor model_loss;  // 0-dim, differentiable
    State post, prior;
    Metrics metrics;           // detached
  };
  LossTerms compute_loss(const ModelInput& input);

  ConvEncoder encoder{nullptr};
  RSSM rssm{nullptr};
  ConvDecoder decoder{nullptr};
  DiscHead reward{nullptr};
  BernoulliHead cont{nullptr};

 private:
  DreamerWorldModelOptions options_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
};

}  // namespace hrssm::world
