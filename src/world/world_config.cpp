#include "world/world_config.h"

#include "common/error.h"

namespace hrssm::world {

void visit(fields::Visitor& v, EncoderOptions& o) {
  v.block("encoder");
  HRSSM_FIELD(v, o, depth);
  HRSSM_FIELD(v, o, minres);
}

void visit(fields::Visitor& v, HeadOptions& o) {
  v.block("heads");
  HRSSM_FIELD(v, o, units);
  HRSSM_FIELD(v, o, layers);
}

void visit(fields::Visitor& v, WorldModelOptions& o) {
  visit(v, o.encoder);
  visit(v, o.rssm);
  visit(v, o.heads);
  v.block("model");
  HRSSM_FIELD(v, o, lr);
  HRSSM_FIELD(v, o, eps);
  HRSSM_FIELD(v, o, grad_clip);
  HRSSM_FIELD(v, o, weight_decay);
  HRSSM_FIELD(v, o, kl_free);
  HRSSM_FIELD(v, o, grad_heads);
  // The hrssm block's keys name fields of the mask and bisimulation modules, spelt their way.
  v.block("hrssm");
  v.field("mask_ratio", o.mask.ratio);
  HRSSM_FIELD(v, o.mask, patch_size);
  v.field("block_size", o.mask.block);
  v.field("mask_per_sequence", o.mask.per_sequence);
  HRSSM_FIELD(v, o, projection_dim);
  v.field("simsr_discount", o.bisim.discount);
  v.field("simsr_reward_next", o.bisim.reward_next);
  v.field("simsr_skip_boundaries", o.bisim.skip_boundaries);
  v.field("simsr_reward_scale", o.bisim.reward_scale);
  HRSSM_FIELD(v, o, encoder_tau);
  HRSSM_FIELD(v, o, dynamics_tau);
  v.block("");
  HRSSM_FIELD(v, o, precision);
}

LossScales read_loss_scales(const Config& c) {
  const std::string block = "loss_scales";
  LossScales scales;
  for (const std::string& key : c.block_keys(block)) scales[key.substr(block.size() + 1)] = c.get<double>(key);
  return scales;
}

int64_t image_size(const Config& config) {
  const auto size = config.get<std::vector<int64_t>>("env.size");
  if (size.size() != 2 || size[0] != size[1]) throw UsageError("config env.size must be a square [n, n] image size");
  return size[0];
}

WorldModelOptions world_model_options(const Config& c, const std::string& agent, int64_t action_dim,
                                      const torch::Device& device) {
  WorldModelOptions o = WorldModelOptions::paper(action_dim, agent);
  fields::read(c, o);
  o.encoder.image_size = image_size(c);
  o.decoder.depth = o.encoder.depth;  // the decoder mirrors the encoder
  o.loss_scales = read_loss_scales(c);
  // -1 (the task's) is resolved to a number where the run is set up (envapi::resolve_bisim_reward_scale);
  // a config that arrives unresolved gets 1, every DMC task's factor.
  if (o.bisim.reward_scale < 0) o.bisim.reward_scale = 1.0;
  o.seed = static_cast<uint64_t>(c.get<int64_t>("seed"));  // the masks draw from Rng(seed).fork("mask")
  o.device = device;
  return o;
}

}  // namespace hrssm::world
