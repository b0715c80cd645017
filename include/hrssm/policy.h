// The public policy API of hrssm (target hrssm::agent; this header needs no LibTorch headers):
// a trained agent's acting networks (encoder, RSSM, actor), loaded from a run directory or from
// a file `hrssm export` wrote, acting on pixel frames with its recurrent state kept inside.
//
//   hrssm::Policy policy = hrssm::load_policy("policy.hrssm");
//   hrssm::EnvPool envs(policy.task(), policy.env_options(), 1, policy.run_seed());
//   envs.reset();
//   std::vector<float> action(policy.action_dim());
//   while (!envs.is_last()[0]) {
//     policy.act(envs.images().data(), 1, envs.is_first().data(), action.data());
//     envs.step(action.data());
//   }
//
// act() is the step `hrssm eval` takes: the online encoder on the frame, one posterior step
// of the RSSM from the kept state (its latent is sampled from the posterior when the run's
// behavior.collect_dyn_sample is on, from torch's global generator), then the actor's mode
// (deterministic) or a sample (PolicyOptions::sample), plus the run's behavior.eval_noise.
// Actions are raw (not clipped); an env clips them to [-1, 1].
//
// Errors (missing or corrupt file, a newer format, a bad device, frames of the wrong batch
// size) are std::runtime_error with a message for the user.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hrssm/env.h"
#include "hrssm/version.h"

namespace hrssm {

struct PolicyOptions {
  std::string device = "cpu";  // cpu, cuda, cuda:N or auto (cuda when available)
  bool sample = false;         // false: the actor's mode (evaluation); true: sample the actor
  // > 0: torch intra-op threads (process-wide), a pthread OpenBLAS pinned to one thread and
  // glibc malloc's mmap/trim thresholds fixed (32 MiB / 1 GiB, 256 MiB top pad), as `hrssm`
  // does, which makes acting faster (docs/changelog.md, "Acting latency"); 0 = leave the
  // process's settings alone.
  int threads = 0;
};

class Policy {
 public:
  ~Policy();
  Policy(Policy&&) noexcept;
  Policy& operator=(Policy&&) noexcept;

  // Forgets the recurrent state: the next act() starts every env from the initial state.
  void reset();

  // One step for n envs. frames: n * height() * width() * 3 uint8 (row-major RGB, as
  // EnvPool::images()); is_first: n bytes, 1 where an episode starts (EnvPool::is_first()), or
  // nullptr = "no episode starts" (after reset() every env starts anyway). Writes n * action_dim()
  // floats. n must stay the same between resets.
  void act(const uint8_t* frames, int n, const uint8_t* is_first, float* actions);
  std::vector<float> act(const uint8_t* frames, int n = 1, const uint8_t* is_first = nullptr);

  // Seeds torch's global generator, which the posterior and actor samples draw from.
  void seed_torch_generator(uint64_t seed);

  int action_dim() const;
  int height() const;  // the frame size the encoder expects
  int width() const;
  const std::string& agent() const;  // dreamerv3, hrssm, ...
  const std::string& task() const;   // the task it was trained on
  uint64_t run_seed() const;         // the run's seed (the eval env streams of hrssm eval)
  // The env settings of the run (size, camera, action repeat, its evaluation distraction).
  EnvOptions env_options() const;
  // What the policy came from, as one JSON object: format, agent, task, frames,
  // gradient_steps, action_dim, image size.
  std::string info_json() const;

 private:
  struct Impl;
  explicit Policy(std::unique_ptr<Impl> impl);
  friend Policy load_policy(const std::string&, const PolicyOptions&);
  std::unique_ptr<Impl> impl_;
};

// `path`: a run directory of `hrssm train` (its config.yaml and checkpoint.pt) or a file of
// `hrssm export`. Needs no optimiser state and no replay. Loading a run's networks seeds
// torch's global generator from the run seed (as `hrssm eval` does).
Policy load_policy(const std::string& path, const PolicyOptions& options = {});

}  // namespace hrssm
