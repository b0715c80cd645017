// The world model's config blocks -> WorldModelOptions: `encoder`, `rssm`, `heads`, `model`,
// `loss_scales` and `hrssm` (configs/configs.yaml; docs/spec.md §1.1), plus the top-level
// `precision`, `seed` and `env.size`. The visit functions below are the blocks' field tables
// (common/fields.h); reading checks that every key of those blocks has a field.
#pragma once

#include <torch/torch.h>

#include <string>

#include "common/config.h"
#include "common/fields.h"
#include "world/world_model.h"

namespace hrssm::world {

// The world model's field table: the encoder, rssm, heads and model blocks, the hrssm block (the
// mask's and the bisimulation's keys with the model's own) and `precision`; not loss_scales
// (one entry per key). The modules' tables are beside them (encoder.h, rssm.h, ...).
void visit(fields::Visitor& v, WorldModelOptions& o);

// The world model of `agent` (see world/variant.h). UsageError for values out of range.
WorldModelOptions world_model_options(const Config& config, const std::string& agent, int64_t action_dim,
                                      const torch::Device& device);

// Square image side from env.size ([64, 64]); non-square sizes are a UsageError.
int64_t image_size(const Config& config);

}  // namespace hrssm::world
