// Config keys -> HrssmWorldModelOptions (docs/spec.md §1.1 "MLR" block, 1.3 CLI-only arguments).
#pragma once

#include "common/config.h"
#include "world/hrssm_world_model.h"

namespace hrssm::world {

// `base` carries the networks and optimiser (the agent's dreamer_world_model_options). Keys:
// mask_ratio, patch_size, block_size, dyn_cont_stoch_size, mbr_scale, simsr_scale,
// simsr_discount, encoder_tau, dynamics_tau, nomlr, nosimsr, seed; when the config defines them,
// also mask_per_sequence, simsr_reward_next, simsr_skip_boundaries (corrections, default off).
// The variant is left at "hrssm" with nomlr / nosimsr applied: make_hrssm_world_model(agent, ...)
// sets the agent's variant and keeps those two switches.
HrssmWorldModelOptions hrssm_world_model_options(const Config& config, DreamerWorldModelOptions base);

}  // namespace hrssm::world
