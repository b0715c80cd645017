// VisualHook: how the distraction layer plugs into an Env without the env layer knowing it.
//
// The Env calls these at fixed points of reset, step and render; the default does nothing.
#pragma once

#include <cstdint>
#include <optional>

#include "common/rng.h"
#include "env/physics.h"
#include "env/visual_style.h"

namespace hrssm::render { class SceneRenderer; }

namespace hrssm::env {

class VisualHook {
 public:
  virtual ~VisualHook() = default;

  // Env::reset(seed) reseeds the hook's own random streams with a seed derived from `seed`.
  virtual void reseed(uint64_t seed) {}
  // At each reset, before the task initialises the episode: a style for this episode. When it
  // differs from the current one the Env restyles its model in place, or recompiles it where it
  // cannot (DMC-GB re-templating; env/restyle.h).
  virtual std::optional<VisualStyle> episode_style(const VisualStyle& base) { return std::nullopt; }
  // After the task reset and the final forward: set up per-episode state (camera walk, colours).
  virtual void on_reset(Physics& p) {}
  // After every control step; count = control steps since reset (1, 2, ...).
  virtual void on_control_step(Physics& p, int count) {}
  // Right before each render, after the last physics call (may write d->cam_xpos/cam_xmat, edit
  // m->mat_rgba, change texture bytes and re-upload them through the renderer).
  virtual void before_render(Physics& p, render::SceneRenderer& renderer) {}
  // Whether composite() needs the per-pixel segmentation.
  virtual bool wants_segmentation() const { return false; }
  // Composite the rendered frame in place. seg: geom id per pixel or -1 (skybox), or null.
  // agent_step: agent steps since reset (0 on the reset frame).
  virtual void composite(const Physics& p, uint8_t* rgb, const int32_t* seg, int width, int height,
                         int agent_step) {}
};

}  // namespace hrssm::env
