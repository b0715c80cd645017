// A trained agent reopened for acting, from a run directory or from an exported policy file
// (`hrssm export`). The file is a checkpoint (train/checkpoint.h: a framed torch archive with a
// format number and a CRC-32C) holding only the acting networks, encoder, RSSM and actor, and
// a meta record {policy_format, hrssm_version, config (the run's config.yaml), agent, task,
// action_dim, height, width, frames, gradient_steps}.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "common/config.h"

namespace hrssm::api {

struct ActingRun {
  Config config;                        // the run's resolved config
  std::unique_ptr<agent::Agent> agent;  // acting networks with the trained weights
  nlohmann::json meta;                  // what info_json() prints (see the file comment)
};

// device auto|cpu|cuda|cuda:N: auto = cuda when torch::cuda::is_available(). UsageError for
// anything else, or cuda without a CUDA device.
torch::Device resolve_device(const std::string& device);

// The networks a policy file holds, by name: encoder, rssm (the world model's online ones), actor.
std::vector<std::pair<std::string, torch::nn::Module*>> acting_modules(agent::Agent& agent);

// <logdir>/config.yaml and checkpoint.pt, or the checkpoint file `checkpoint` when not empty
// (the world model and actor-critic; optimisers are not read). UsageError when either is
// missing or the checkpoint does not fit the config.
ActingRun load_run_dir(const std::string& logdir, const torch::Device& device, const std::string& checkpoint = "");
// An exported file. UsageError naming the file when it is missing, truncated, corrupt, a
// training checkpoint, or of a policy format newer than kPolicyFormat.
ActingRun load_policy_file(const std::string& path, const torch::Device& device);
// A run directory or a policy file, by what `path` is.
ActingRun load_acting_run(const std::string& path, const torch::Device& device);

// An untrained agent of `config` (its task sets the action size), as a policy of 0 frames: for
// benchmarks and tests that need a policy file without a training run.
ActingRun untrained_acting_run(const Config& config, const torch::Device& device);

// Writes run's acting networks and meta (policy_format set to `format`) to `path` atomically.
void write_policy_file(const std::string& path, ActingRun& run, int format);
// `hrssm export`: the run directory's policy (of `checkpoint` when not empty, else of its
// checkpoint.pt) to `out`; returns the meta written plus "policy" (the path) and "bytes".
nlohmann::json export_policy(const std::string& logdir, const std::string& out, const std::string& checkpoint = "");

}  // namespace hrssm::api
