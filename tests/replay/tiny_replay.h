// Test helpers: a replay of tiny 2x2x3 images whose steps carry their identity, and the rows of
// a sampled batch decoded back into (episode tag, step) pairs.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "replay/replay.h"

namespace hrssm::replay {
namespace {

// Tiny 2x2x3 images; every step carries its identity: image[0] = episode tag, image[1] = step
// index inside the episode, action = (tag, step), reward = 100 * tag + step.
constexpr int kH = 2, kW = 2, kC = 3, kA = 2;

ReplayOptions tiny_options(int64_t capacity = 1000, int envs = 1, int64_t chunk = 3) {
  ReplayOptions o;
  o.height = kH;
  o.width = kW;
  o.channels = kC;
  o.action_dim = kA;
  o.num_envs = envs;
  o.capacity = capacity;
  o.chunk_steps = chunk;
  return o;
}

void add_step(Replay& r, int env, int tag, int step, bool last_is_terminal = false) {
  uint8_t image[kH * kW * kC] = {};
  image[0] = static_cast<uint8_t>(tag);
  image[1] = static_cast<uint8_t>(step);
  image[11] = 200;
  const float action[kA] = {static_cast<float>(tag), static_cast<float>(step)};
  Transition t;
  t.image = image;
  t.action = step == 0 ? nullptr : action;
  t.reward = 100.f * tag + step;
  t.is_first = step == 0;
  t.is_terminal = last_is_terminal;
  r.add(env, t);
}

void add_episode(Replay& r, int env, int tag, int length) {
  for (int s = 0; s < length; ++s) add_step(r, env, tag, s);
  r.end_episode(env);
}

struct Step {
  int tag, step;
  bool first;
};

std::vector<std::vector<Step>> rows_of(const Batch& b) {
  std::vector<std::vector<Step>> rows;
  const auto image = b.image.accessor<uint8_t, 5>();
  const auto first = b.is_first.accessor<bool, 2>();
  const auto action = b.action.accessor<float, 3>();
  const auto reward = b.reward.accessor<float, 2>();
  for (int64_t i = 0; i < b.image.size(0); ++i) {
    rows.emplace_back();
    for (int64_t t = 0; t < b.image.size(1); ++t) {
      const int tag = image[i][t][0][0][0], step = image[i][t][0][0][1];
      EXPECT_EQ(image[i][t][1][1][2], 200);
      EXPECT_EQ(reward[i][t], 100.f * tag + step);
      // Actions follow their step; the reset step's action is zero.
      EXPECT_EQ(action[i][t][0], step == 0 ? 0.f : tag);
      EXPECT_EQ(action[i][t][1], static_cast<float>(step));
      rows.back().push_back(Step{tag, step, first[i][t]});
    }
  }
  return rows;
}

}  // namespace
}  // namespace hrssm::replay
