#include "distract/hook_chain.h"

#include "common/rng.h"

namespace hrssm::distract {

uint64_t HookChain::seed_for(uint64_t seed, size_t i) { return Rng(seed).fork("hook", i).next_u64(); }

void HookChain::reseed(uint64_t seed) {
  for (size_t i = 0; i < hooks_.size(); ++i) hooks_[i]->reseed(seed_for(seed, i));
}

std::optional<env::VisualStyle> HookChain::episode_style(const env::VisualStyle& base) {
  // Each member restyles the result of the previous ones.
  std::optional<env::VisualStyle> style;
  for (auto& h : hooks_)
    if (auto s = h->episode_style(style ? *style : base)) style = s;
  return style;
}

void HookChain::on_reset(env::Physics& p) {
  for (auto& h : hooks_) h->on_reset(p);
}

void HookChain::on_control_step(env::Physics& p, int count) {
  for (auto& h : hooks_) h->on_control_step(p, count);
}

void HookChain::before_render(env::Physics& p, render::SceneRenderer& renderer) {
  for (auto& h : hooks_) h->before_render(p, renderer);
}

bool HookChain::wants_segmentation() const {
  for (auto& h : hooks_)
    if (h->wants_segmentation()) return true;
  return false;
}

void HookChain::composite(const env::Physics& p, uint8_t* rgb, const int32_t* seg, int width, int height,
                          int agent_step) {
  for (auto& h : hooks_) h->composite(p, rgb, seg, width, height, agent_step);
}

}  // namespace hrssm::distract
