#include "world/world_config.h"

#include "common/error.h"

namespace hrssm::world {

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
  // The hrssm block: the mask's keys, the projection, the bisimulation's keys, the EMA rates.
  visit(v, o.mask);
  v.block("hrssm");
  HRSSM_FIELD(v, o, projection_dim);
  visit(v, o.bisim);
  v.block("hrssm");
  HRSSM_FIELD(v, o.bisim, simsr_reward_scale);  // the task's -1 resolved by the run setup
  HRSSM_FIELD(v, o, encoder_tau);
  HRSSM_FIELD(v, o, dynamics_tau);
  v.block("");
  HRSSM_FIELD(v, o, precision);
}

namespace {

// -1 (the task's) is resolved to a number where the run is set up (envapi::resolve_bisim_reward_scale);
// options that arrive unresolved get 1, every DMC task's factor.
void resolve_unset_reward_scale(BisimOptions& bisim) {
  if (bisim.simsr_reward_scale < 0) bisim.simsr_reward_scale = 1.0;
}

}  // namespace

WorldModelOptions::WorldModelOptions() {
  fields::load_defaults(*this);
  loss_scales = read_loss_scales(config_defaults());
  encoder.image_size = image_size(config_defaults());
  resolve_unset_reward_scale(bisim);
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
  resolve_unset_reward_scale(o.bisim);
  o.seed = static_cast<uint64_t>(c.get<int64_t>("seed"));  // the masks draw from Rng(seed).fork("mask")
  o.device = device;
  return o;
}

}  // namespace hrssm::world
