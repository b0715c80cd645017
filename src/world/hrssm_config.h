// Config keys of the HRSSM parts -> WorldModelOptions (docs/spec.md §1.1 "MLR" block, 1.3
// CLI-only arguments).
#pragma once

#include "common/config.h"
#include "world/world_model.h"

namespace hrssm::world {

// Sets the masking, projection, EMA and the mbr / simsr terms of `options` from the keys
// mask_ratio, patch_size, block_size, dyn_cont_stoch_size, mbr_scale, simsr_scale,
// simsr_discount, encoder_tau, dynamics_tau, nomlr, nosimsr, seed; when the config defines them,
// also mask_per_sequence, simsr_reward_next, simsr_skip_boundaries (corrections, default off).
// nomlr / nosimsr set their term's scale to 0 (the term is then not built).
void read_hrssm_options(const Config& config, WorldModelOptions& options);

}  // namespace hrssm::world
