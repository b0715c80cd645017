// SceneRenderer: MuJoCo visual state of one environment, rendering through the thread's context.
#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "render/gl_context.h"
#include "render/model_fingerprint.h"
#include "render/renderer.h"
#include "render/segmentation.h"

namespace hrssm::render {

namespace {

// Fast quality's default shadow map side (RenderOptions::shadow_size explains the choice).
constexpr int kFastShadowSize = 1024;

// Reference quality keeps the model's offscreen buffer (MuJoCo default 640x480, 4x MSAA, as
// dm_control renders); fast quality sizes it to the image, turns MSAA off and caps the shadow
// map. mjr_makeContext reads these fields from the model, so a shallow copy of the mjModel
// struct carries them (the copy shares every array with the original and is only read during
// the call).
mjModel buffer_model(const mjModel* m, const RenderOptions& opt) {
  mjModel copy = *m;
  auto& g = copy.vis.global;
  if (opt.reference_quality) {
    g.offwidth = std::max(g.offwidth, opt.width);
    g.offheight = std::max(g.offheight, opt.height);
  } else {
    g.offwidth = opt.width;
    g.offheight = opt.height;
    copy.vis.quality.offsamples = 0;
  }
  int& shadow = copy.vis.quality.shadowsize;
  if (opt.shadow_size > 0) {
    shadow = opt.shadow_size;
  } else if (!opt.reference_quality) {
    shadow = std::min(shadow, kFastShadowSize);
  }
  return copy;
}

// Room for every geom, site and tendon segment MuJoCo may add, plus decorations.
int scene_capacity(const mjModel* m) { return 1000 + 4 * (m->ngeom + m->nsite + m->ntendon); }

}  // namespace

// One mjrContext in one thread's GL context (GL objects cannot cross contexts).
struct ThreadTarget {
  std::weak_ptr<detail::GlContext> gl;
  const mjModel* model = nullptr;
  ModelFingerprint made_from;  // of the model data the GL copies were made from
  mjrContext con;
  std::vector<int> pending_textures;  // uploaded on another thread, to re-upload here
};

struct SceneRenderer::Impl {
  RenderOptions opt;
  const mjModel* scene_model = nullptr;
  uint64_t scene_layout = 0;
  mjvScene scn;
  mjvOption vopt;
  mjvCamera cam;
  mjvPerturb pert;
  std::vector<std::unique_ptr<ThreadTarget>> targets;
  std::vector<uint8_t> gl_pixels;  // bottom row first, as GL reads them
  std::vector<int32_t> segid_table;

  explicit Impl(const RenderOptions& o) : opt(o), gl_pixels(size_t(o.width) * o.height * 3) {
    mjv_defaultScene(&scn);
    mjv_defaultOption(&vopt);
    mjv_defaultCamera(&cam);
    mjv_defaultPerturb(&pert);
    cam.type = mjCAMERA_FIXED;
  }

  ~Impl() {
    detail::GlContext* mine = detail::existing_thread_context();
    for (auto& t : targets) {
      auto gl = t->gl.lock();
      // Objects of another thread's context are freed when that context is destroyed.
      if (gl && gl.get() == mine) {
        gl->make_current();
        mjr_freeContext(&t->con);
      }
    }
    mjv_freeScene(&scn);
  }

  void ensure_scene(const mjModel* m, const ModelFingerprint& fp) {
    if (scene_model == m && scene_layout == fp.layout) return;
    mjv_freeScene(&scn);
    mjv_makeScene(m, &scn, scene_capacity(m));
    scene_model = m;
    scene_layout = fp.layout;
  }

  // The calling thread's mjrContext for m, created (or re-created for a new model, a new layout
  // or, when check_content is set, changed texture/mesh data) as needed.
  ThreadTarget& target(const mjModel* m, const ModelFingerprint& fp, bool check_content) {
    std::shared_ptr<detail::GlContext> gl = detail::thread_context();
    targets.erase(std::remove_if(targets.begin(), targets.end(),
                                 [](const auto& t) { return t->gl.expired(); }),
                  targets.end());
    ThreadTarget* t = nullptr;
    for (auto& cand : targets) {
      if (cand->gl.lock() == gl) t = cand.get();
    }
    if (!t) {
      targets.push_back(std::make_unique<ThreadTarget>());
      t = targets.back().get();
      t->gl = gl;
      mjr_defaultContext(&t->con);
    }
    const bool stale = t->model != m || t->made_from.layout != fp.layout ||
                       (check_content && t->made_from.content != fp.content);
    if (stale) {
      if (t->model) mjr_freeContext(&t->con);
      const mjModel sized = buffer_model(m, opt);
      mjr_makeContext(&sized, &t->con, mjFONTSCALE_50);
      t->model = m;
      t->made_from = fp;
      t->pending_textures.clear();  // a fresh context uploads every texture
    }
    for (int texid : t->pending_textures) mjr_uploadTexture(m, &t->con, texid);
    t->pending_textures.clear();
    mjr_setBuffer(mjFB_OFFSCREEN, &t->con);
    return *t;
  }

  // Renders the scene into gl_pixels with the current flags.
  void draw_and_read(const ThreadTarget& t) {
    const mjrRect viewport{0, 0, opt.width, opt.height};
    mjr_render(viewport, &scn, &t.con);
    mjr_readPixels(gl_pixels.data(), nullptr, viewport, &t.con);
  }

  void copy_flipped(uint8_t* rgb) const {
    const size_t row = size_t(opt.width) * 3;
    for (int y = 0; y < opt.height; ++y) {
      std::memcpy(rgb + size_t(y) * row, gl_pixels.data() + size_t(opt.height - 1 - y) * row, row);
    }
  }

  void decode_flipped(int32_t* seg) {
    build_segid_table(scn, segid_table);
    const size_t row = size_t(opt.width) * 3;
    for (int y = 0; y < opt.height; ++y) {
      decode_segmentation_row(gl_pixels.data() + size_t(opt.height - 1 - y) * row, opt.width,
                              segid_table, seg + size_t(y) * opt.width);
    }
  }
};

SceneRenderer::SceneRenderer(const RenderOptions& opt) : impl_(nullptr), opt_(opt) {
  if (opt.width <= 0 || opt.height <= 0) {
    throw UsageError("render size must be positive, got " + std::to_string(opt.width) + "x" +
                     std::to_string(opt.height));
  }
  if (opt.shadow_size < 0) {
    throw UsageError("render shadow size must be >= 0, got " + std::to_string(opt.shadow_size));
  }
  impl_ = new Impl(opt);
}

SceneRenderer::~SceneRenderer() { delete impl_; }

void SceneRenderer::render(const mjModel* m, mjData* d, int camera_id, uint8_t* rgb, int32_t* seg) {
  if (!m || !d) throw UsageError("render: null model or data");
  if (camera_id < 0 || camera_id >= m->ncam) {
    throw UsageError("render: camera id " + std::to_string(camera_id) + " out of range (model has " +
                     std::to_string(m->ncam) + " cameras)");
  }
  Impl& s = *impl_;
  const ModelFingerprint fp = fingerprint(m);
  s.ensure_scene(m, fp);
  ThreadTarget& t = s.target(m, fp, /*check_content=*/true);
  s.cam.fixedcamid = camera_id;
  mjv_updateScene(m, d, &s.vopt, &s.pert, &s.cam, mjCAT_ALL, &s.scn);

  s.scn.flags[mjRND_SHADOW] = opt_.shadows;
  s.scn.flags[mjRND_SEGMENT] = 0;
  s.scn.flags[mjRND_IDCOLOR] = 0;
  s.draw_and_read(t);
  s.copy_flipped(rgb);
  if (!seg) return;

  s.scn.flags[mjRND_SEGMENT] = 1;
  s.scn.flags[mjRND_IDCOLOR] = 1;
  s.draw_and_read(t);
  s.scn.flags[mjRND_SEGMENT] = 0;
  s.scn.flags[mjRND_IDCOLOR] = 0;
  s.decode_flipped(seg);
}

void SceneRenderer::upload_texture(const mjModel* m, int texid) {
  if (!m) throw UsageError("upload_texture: null model");
  if (texid < 0 || texid >= m->ntex) {
    throw UsageError("upload_texture: texture id " + std::to_string(texid) +
                     " out of range (model has " + std::to_string(m->ntex) + " textures)");
  }
  // The bytes already changed, so the content fingerprint no longer matches: look the context
  // up without that check (the upload is what brings it up to date) and record the new content.
  const ModelFingerprint fp = fingerprint(m);
  ThreadTarget& here = impl_->target(m, fp, /*check_content=*/false);
  mjr_uploadTexture(m, &here.con, texid);
  here.made_from = fp;
  for (auto& t : impl_->targets) {
    if (t.get() != &here && t->model == m) {
      t->pending_textures.push_back(texid);
      t->made_from.content = fp.content;  // in sync once the pending upload runs
    }
  }
}

}  // namespace hrssm::render
