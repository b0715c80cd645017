#include "train/collector.h"

#include <stdexcept>
#include <utility>

namespace hrssm::train {

Collector::Collector(env::EnvPool& envs, replay::Replay& replay, EpisodeCallback on_episode_end)
    : envs_(envs),
      replay_(replay),
      on_episode_end_(std::move(on_episode_end)),
      actions_(static_cast<size_t>(envs.size()) * envs.action_dim(), 0.f),
      episode_return_(envs.size(), 0.0),
      episode_length_(envs.size(), 0) {}

void Collector::begin_episode(int i) {
  replay::Transition first;
  first.image = envs_.images().data() + static_cast<size_t>(i) * envs_.image_bytes();
  first.is_first = true;
  replay_.add(i, first);
  episode_return_[i] = 0.0;
  episode_length_[i] = 0;
}

void Collector::start_episodes(const std::vector<uint64_t>& seeds) {
  if (seeds.size() != static_cast<size_t>(envs_.size()))
    throw std::logic_error("Collector::start_episodes: one seed per env needed");
  for (int i = 0; i < envs_.size(); ++i) envs_.env(i).reset(seeds[i]);
  // The pool's buffers are refreshed by a (cheap) per-env reset through the pool.
  for (int i = 0; i < envs_.size(); ++i) envs_.reset(i);
  for (int i = 0; i < envs_.size(); ++i) begin_episode(i);
}

void Collector::step() {
  envs_.step(actions_.data());
  const int a_dim = envs_.action_dim();
  const int bytes = envs_.image_bytes();
  for (int i = 0; i < envs_.size(); ++i) {
    replay::Transition t;
    t.image = envs_.images().data() + static_cast<size_t>(i) * bytes;
    t.action = actions_.data() + static_cast<size_t>(i) * a_dim;
    t.reward = envs_.rewards()[i];
    t.is_terminal = envs_.is_terminal()[i] != 0;
    replay_.add(i, t);
    episode_return_[i] += envs_.rewards()[i];
    episode_length_[i] += 1;
    if (!envs_.is_last()[i]) continue;
    on_episode_end_({i, episode_return_[i], episode_length_[i]});
    if (!t.is_terminal) replay_.end_episode(i);
    envs_.reset(i);
    begin_episode(i);
  }
}

}  // namespace hrssm::train
