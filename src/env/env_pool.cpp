#include "env/env_pool.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace hrssm::env {

EnvPool::EnvPool(int num_envs, int threads, const EnvFactory& make_env)
    : pool_(std::max(1, std::min(threads, num_envs))), envs_(num_envs) {
  if (num_envs < 1) throw std::invalid_argument("EnvPool needs at least one env");
  pool_.parallel_for(num_envs, [&](int i) { envs_[i] = make_env(i); });
  action_dim_ = envs_[0]->action_dim();
  obs_dim_ = envs_[0]->obs_dim();
  const auto& cfg = envs_[0]->config();
  image_bytes_ = cfg.render ? cfg.width * cfg.height * 3 : 0;
  images_.assign(static_cast<size_t>(num_envs) * image_bytes_, 0);
  rewards_.assign(num_envs, 0.f);
  discounts_.assign(num_envs, 1.f);
  is_first_.assign(num_envs, 0);
  is_last_.assign(num_envs, 0);
  is_terminal_.assign(num_envs, 0);
  obs_.assign(static_cast<size_t>(num_envs) * obs_dim_, 0.0);
  success_.assign(num_envs, -1);
}

void EnvPool::gather(int i) {
  const TimeStep& ts = envs_[i]->last();
  if (image_bytes_) std::memcpy(images_.data() + static_cast<size_t>(i) * image_bytes_, ts.image.data(), image_bytes_);
  rewards_[i] = static_cast<float>(ts.reward);
  discounts_[i] = static_cast<float>(ts.discount);
  is_first_[i] = ts.is_first;
  is_last_[i] = ts.is_last;
  is_terminal_[i] = ts.is_terminal;
  success_[i] = ts.success;
  std::copy(ts.obs.begin(), ts.obs.end(), obs_.begin() + static_cast<size_t>(i) * obs_dim_);
}

void EnvPool::reset_all() {
  pool_.parallel_for(size(), [&](int i) {
    envs_[i]->reset();
    gather(i);
  });
}

void EnvPool::reset(int i) {
  // Runs on env i's own worker so its GL context stays on one thread.
  pool_.parallel_for(size(), [&](int j) {
    if (j != i) return;
    envs_[j]->reset();
    gather(j);
  });
}

void EnvPool::step(const float* actions) {
  pool_.parallel_for(size(), [&](int i) {
    envs_[i]->step(actions + static_cast<size_t>(i) * action_dim_);
    gather(i);
  });
}

}  // namespace hrssm::env
