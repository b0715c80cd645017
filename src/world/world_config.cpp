#include "world/world_config.h"

#include "common/error.h"

namespace hrssm::world {
namespace {

void read_networks(const Config& c, WorldModelOptions& o) {
  const ConfigBlock encoder(c, "encoder");
  o.encoder.image_size = image_size(c);
  o.encoder.depth = encoder.get<int64_t>("depth");
  o.encoder.minres = encoder.get<int64_t>("minres");
  encoder.expect_all_read();
  o.decoder.depth = o.encoder.depth;  // the decoder mirrors the encoder

  const ConfigBlock rssm(c, "rssm");
  o.rssm.deter = rssm.get<int64_t>("deter");
  o.rssm.hidden = rssm.get<int64_t>("hidden");
  o.rssm.stoch = rssm.get<int64_t>("stoch");
  o.rssm.discrete = rssm.get<int64_t>("classes");
  o.rssm.unimix = rssm.get<double>("unimix");
  rssm.expect_all_read();

  const ConfigBlock heads(c, "heads");
  o.heads.units = heads.get<int64_t>("units");
  o.heads.layers = heads.get<int64_t>("layers");
  heads.expect_all_read();
}

void read_optimisation(const Config& c, WorldModelOptions& o) {
  const ConfigBlock model(c, "model");
  o.lr = model.get<double>("lr");
  o.eps = model.get<double>("eps");
  o.grad_clip = model.get<double>("grad_clip");
  o.weight_decay = model.get<double>("weight_decay");
  o.kl_free = model.get<double>("kl_free");
  o.grad_heads = model.get<std::vector<std::string>>("grad_heads");
  model.expect_all_read();
  o.precision = c.get<int>("precision");

  o.loss_scales = read_loss_scales(c);
}

void read_hrssm(const Config& c, WorldModelOptions& o) {
  const ConfigBlock h(c, "hrssm");
  o.mask.ratio = h.get<double>("mask_ratio");
  o.mask.patch_size = h.get<int64_t>("patch_size");
  o.mask.block = h.get<int64_t>("block_size");
  o.mask.per_sequence = h.get<bool>("mask_per_sequence");
  o.projection_dim = h.get<int64_t>("projection_dim");
  o.bisim.discount = h.get<double>("simsr_discount");
  o.bisim.reward_next = h.get<bool>("simsr_reward_next");
  o.bisim.skip_boundaries = h.get<bool>("simsr_skip_boundaries");
  // -1 (the task's) is resolved to a number where the run is set up (envapi::resolve_bisim_reward_scale);
  // a config that arrives unresolved gets 1, every DMC task's factor.
  const double reward_scale = h.get<double>("simsr_reward_scale");
  o.bisim.reward_scale = reward_scale < 0 ? 1.0 : reward_scale;
  o.encoder_tau = h.get<double>("encoder_tau");
  o.dynamics_tau = h.get<double>("dynamics_tau");
  h.expect_all_read();
  o.seed = static_cast<uint64_t>(c.get<int64_t>("seed"));  // the masks draw from Rng(seed).fork("mask")
}

}  // namespace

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
  read_networks(c, o);
  read_optimisation(c, o);
  read_hrssm(c, o);
  o.device = device;
  return o;
}

}  // namespace hrssm::world
