// Checkpoints: modules + optimizers in one torch archive, plus a JSON of counters and RNG states,
// written atomically so that a crash mid-write never leaves a broken or half-old checkpoint.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "common/atomic_file.h"  // atomic_write, used for every file of a run
#include "common/rng_json.h"

namespace hrssm::train {

// What goes into a checkpoint, by name. The pointers must outlive the call.
struct CheckpointParts {
  std::vector<std::pair<std::string, torch::nn::Module*>> modules;
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> optimizers;
};

// Saves the parameters and buffers of every module, the state of every optimizer and `meta`
// (counters, RNG states, config) to `path` atomically.
void save_checkpoint(const std::string& path, const CheckpointParts& parts, const nlohmann::json& meta);
// The file carries a CRC-32C of the archive and its length (see checkpoint.cpp).
// Loads into the given parts (tensors go to `device`) and returns the meta JSON. UsageError
// naming the file when it is missing, truncated, corrupt (checksum), of a newer format, or does
// not match the parts.
nlohmann::json load_checkpoint(const std::string& path, const CheckpointParts& parts,
                               const torch::Device& device = torch::kCPU);

}  // namespace hrssm::train
