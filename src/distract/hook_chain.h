// HookChain: several distraction mechanisms as one VisualHook, called in a fixed order
// (DCS: background, camera, colour; docs/tasks.md §5c). Each member gets its own seed stream.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "env/visual_hook.h"

namespace hrssm::distract {

class HookChain : public env::VisualHook {
 public:
  void add(std::unique_ptr<env::VisualHook> hook) { hooks_.push_back(std::move(hook)); }
  env::VisualHook* at(size_t i) const { return hooks_.at(i).get(); }
  size_t size() const { return hooks_.size(); }

  // Member i is reseeded with seed_for(seed, i).
  static uint64_t seed_for(uint64_t seed, size_t i);

  void reseed(uint64_t seed) override;
  std::optional<env::VisualStyle> episode_style(const env::VisualStyle& base) override;
  void on_reset(env::Physics& p) override;
  void on_control_step(env::Physics& p, int count) override;
  void before_render(env::Physics& p, render::SceneRenderer& renderer) override;
  bool wants_segmentation() const override;
  void composite(const env::Physics& p, uint8_t* rgb, const int32_t* seg, int width, int height,
                 int agent_step) override;

 private:
  std::vector<std::unique_ptr<env::VisualHook>> hooks_;
};

}  // namespace hrssm::distract
