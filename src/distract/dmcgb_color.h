// DMC-GB color_easy / color_hard (docs/tasks.md §5b): a new colour preset per episode.
//
// At every reset a preset index ~ U{0..99} is drawn from the hook's own stream and the model takes
// that style (floor grid, "self" material, sky top colour), restyled in place with the bytes a
// recompile would give (env/restyle.h). No compositing.
#pragma once

#include "common/rng.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

class DmcgbColorHook : public env::VisualHook {
 public:
  DmcgbColorHook(bool hard, uint64_t seed);

  void reseed(uint64_t seed) override;
  std::optional<env::VisualStyle> episode_style(const env::VisualStyle& base) override;

  // The preset index of the current episode (-1 before the first reset).
  int preset_index() const { return index_; }

 private:
  bool hard_;
  Rng rng_;
  int index_ = -1;
};

}  // namespace hrssm::distract
