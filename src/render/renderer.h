// Offscreen MuJoCo rendering (render layer).
//
// GL contexts are per thread: the first SceneRenderer used on a thread creates that thread's
// offscreen context (OSMesa on CPU, EGL where a GPU driver exists; see GlBackend). A
// SceneRenderer owns the MuJoCo visual state of one environment (mjvScene, mjvOption, mjrContext)
// and renders camera images into caller buffers, top row first.
//
// Backends: MuJoCo 2.2.2 binds its GL entry points once per process, so the first context fixes
// the backend for the process (set_default_backend afterwards with another one throws).
// Threads: a SceneRenderer may be used from any thread, one thread at a time; it keeps one
// mjrContext per thread it has rendered on (GL objects cannot cross contexts). Pin each
// renderer to one worker thread to avoid the duplicate contexts.
#pragma once

#include <cstdint>
#include <string>

#include <mujoco/mujoco.h>

namespace hrssm::render {

enum class GlBackend { Auto, OSMesa, EGL };

// Parses "auto" | "osmesa" | "egl"; throws UsageError otherwise.
GlBackend parse_backend(const std::string& name);
const char* backend_name(GlBackend b);
// Backend used by contexts created from now on (process-wide; set once from --gl).
void set_default_backend(GlBackend b);
// The backend Auto resolves to on this machine (EGL when a GPU EGL device works, else OSMesa).
GlBackend resolved_backend();

// Render quality. Fast: offscreen buffer sized to the image, no MSAA, shadow map at most 1024
// (see shadow_size). Reference: MuJoCo's
// 640x480 offscreen buffer with 4x MSAA and 2048 shadow maps, as dm_control renders.
struct RenderOptions {
  int width = 64;
  int height = 64;
  bool reference_quality = false;
  bool shadows = true;
  // Shadow map side in texels. 0 = automatic: reference quality keeps the model's (2048 in every
  // DMC model); fast quality uses min(model's, 1024): on OSMesa the 2048 map is memory-bound and
  // costs more CPU per frame, while at 64x64 the 1024 map changes at most 2 pixels of a frame
  // on the DMC tasks (`build/bench/bench_render`, docs/performance.md). > 0 forces a size.
  int shadow_size = 0;
};

class SceneRenderer {
 public:
  explicit SceneRenderer(const RenderOptions& opt);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Renders camera `camera_id` (fixed-camera semantics: the pose comes from d->cam_xpos and
  // d->cam_xmat as the last mj_forward/mj_step1 or a distraction left them).
  // rgb: height*width*3 bytes, row 0 = top of the image. seg (may be null): height*width ints,
  // the id of the geom seen at each pixel, or -1 where the skybox/background shows (-2 where a
  // drawn element that is not a geom shows, e.g. a site or tendon: see render/segmentation.h).
  // seg costs a second render pass with MuJoCo's id-colour segmentation.
  // (Re)creates the mjrContext when the model pointer changes or the thread changes, and also
  // when the model's texture/mesh data no longer match what was uploaded (a sampled fingerprint:
  // a recompiled model may reuse the old one's address; see render/model_fingerprint.h).
  void render(const mjModel* m, mjData* d, int camera_id, uint8_t* rgb, int32_t* seg = nullptr);

  // Re-uploads texture `texid` of m (after its bytes in m->tex_rgb changed). Much cheaper than
  // the context rebuild that render() would otherwise do on noticing the change (and catches
  // changes too small for the sampled fingerprint).
  void upload_texture(const mjModel* m, int texid);

  const RenderOptions& options() const { return opt_; }

 private:
  struct Impl;
  Impl* impl_;
  RenderOptions opt_;
};

}  // namespace hrssm::render
