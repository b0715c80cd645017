// EnvPool: N environments stepped on a thread pool into preallocated batch buffers.
//
// Env i always runs on worker i % threads (its GL context is thread-affine), and each env only
// touches its own slot of the buffers, so results are identical to stepping the envs one by one.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "common/thread_pool.h"
#include "env/env.h"

namespace hrssm::env {

class EnvPool {
 public:
  using EnvFactory = std::function<std::unique_ptr<Env>(int index)>;

  // Builds the envs on their own worker threads (so their GL state is created there).
  EnvPool(int num_envs, int threads, const EnvFactory& make_env);

  int size() const { return static_cast<int>(envs_.size()); }
  int action_dim() const { return action_dim_; }
  int obs_dim() const { return obs_dim_; }
  int image_bytes() const { return image_bytes_; }

  // Resets every env (env i from its own stream).
  void reset_all();
  // actions: size() * action_dim() floats, row i for env i. Envs whose last step was LAST reset.
  void step(const float* actions);
  // Resets only env i (e.g. at the start of an evaluation).
  void reset(int i);

  // Batch views of the latest time step of every env, row i = env i.
  const std::vector<uint8_t>& images() const { return images_; }   // size * H*W*3
  const std::vector<float>& rewards() const { return rewards_; }
  const std::vector<float>& discounts() const { return discounts_; }
  const std::vector<uint8_t>& is_first() const { return is_first_; }
  const std::vector<uint8_t>& is_last() const { return is_last_; }
  const std::vector<uint8_t>& is_terminal() const { return is_terminal_; }
  const std::vector<double>& obs() const { return obs_; }          // size * obs_dim
  // TimeStep::success per env: -1 (no metric), 0 or 1.
  const std::vector<int8_t>& success() const { return success_; }

  Env& env(int i) { return *envs_[i]; }

 private:
  void gather(int i);

  ThreadPool pool_;
  std::vector<std::unique_ptr<Env>> envs_;
  int action_dim_ = 0, obs_dim_ = 0, image_bytes_ = 0;
  std::vector<uint8_t> images_;
  std::vector<float> rewards_, discounts_;
  std::vector<uint8_t> is_first_, is_last_, is_terminal_;
  std::vector<double> obs_;
  std::vector<int8_t> success_;
};

}  // namespace hrssm::env
