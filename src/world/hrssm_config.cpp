#include "world/hrssm_config.h"

namespace hrssm::world {
namespace {

bool flag(const Config& c, const std::string& key) { return c.has(key) && c.get<bool>(key); }

}  // namespace

void read_hrssm_options(const Config& c, WorldModelOptions& o) {
  o.mask.ratio = c.get<double>("mask_ratio");
  o.mask.patch_size = c.get<int64_t>("patch_size");
  o.mask.block = c.get<int64_t>("block_size");
  o.mask.per_sequence = flag(c, "mask_per_sequence");
  o.projection_dim = c.get<int64_t>("dyn_cont_stoch_size");
  o.mbr_scale = c.get<bool>("nomlr") ? 0.0 : c.get<double>("mbr_scale");
  o.simsr_scale = c.get<bool>("nosimsr") ? 0.0 : c.get<double>("simsr_scale");
  o.bisim.discount = c.get<double>("simsr_discount");
  o.bisim.reward_next = flag(c, "simsr_reward_next");
  o.bisim.skip_boundaries = flag(c, "simsr_skip_boundaries");
  o.encoder_tau = c.get<double>("encoder_tau");
  o.dynamics_tau = c.get<double>("dynamics_tau");
  o.seed = static_cast<uint64_t>(c.get<int64_t>("seed"));
}

}  // namespace hrssm::world
