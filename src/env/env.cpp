#include "env/env.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <list>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "env/restyle.h"

namespace hrssm::env {

mjModel* compile_mjcf(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* fname = "model.xml";
  if (mj_makeEmptyFileVFS(&vfs, fname, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(&vfs);
    throw std::runtime_error("MuJoCo VFS: cannot allocate the model file");
  }
  const int idx = mj_findFileVFS(&vfs, fname);
  std::memcpy(vfs.filedata[idx], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* m = mj_loadXML(fname, &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("MJCF compile error: ") + error);
  return m;
}

namespace {

// Compiled models keyed by their MJCF text. Compiling is slow (the 800x4800 skybox texture is
// generated every time) and every env of a run uses the same document, so each document is
// compiled once per process and every Env takes a private copy (tasks edit model fields).
// A small LRU bound keeps styles that cannot be restyled in place (env/restyle.h) from growing
// memory.
class ModelCache {
 public:
  mjModel* copy_of(const std::string& xml) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == xml) {
        entries_.splice(entries_.begin(), entries_, it);
        return mj_copyModel(nullptr, it->second);
      }
    }
    mjModel* m = compile_mjcf(xml);
    entries_.emplace_front(xml, m);
    if (entries_.size() > kCapacity) {
      mj_deleteModel(entries_.back().second);
      entries_.pop_back();
    }
    return mj_copyModel(nullptr, m);
  }
  ~ModelCache() {
    for (auto& e : entries_) mj_deleteModel(e.second);
  }

 private:
  static constexpr size_t kCapacity = 8;
  std::mutex mu_;
  std::list<std::pair<std::string, mjModel*>> entries_;
};

ModelCache& model_cache() {
  static ModelCache cache;
  return cache;
}

}  // namespace

Env::Env(std::unique_ptr<Task> task, const EnvConfig& cfg, uint64_t seed)
    : task_(std::move(task)),
      traits_(task_->traits()),
      controller_(&task_->controller()),
      cfg_(cfg),
      style_(cfg.style),
      rng_(seed) {
  if (cfg_.camera < 0) cfg_.camera = traits_.default_camera;
  compile(style_);
  if (cfg_.render) {
    render::RenderOptions ro;
    ro.width = cfg_.width;
    ro.height = cfg_.height;
    ro.reference_quality = cfg_.reference_quality;
    ro.shadows = cfg_.shadows;
    renderer_ = std::make_unique<render::SceneRenderer>(ro);
  }
  time_limit_ = cfg_.time_limit_steps > 0 ? cfg_.time_limit_steps : traits_.time_limit_steps;
  std::vector<double> obs;
  task_->observe(phys_, obs);
  obs_dim_ = static_cast<int>(obs.size());
}

Env::~Env() {
  if (phys_.d) mj_deleteData(phys_.d);
  if (phys_.m) mj_deleteModel(phys_.m);
}

void Env::compile(const VisualStyle& style) {
  mjModel* m = model_cache().copy_of(task_->mjcf(style));
  mjData* d = mj_makeData(m);
  if (phys_.d) mj_deleteData(phys_.d);
  if (phys_.m) mj_deleteModel(phys_.m);
  phys_.m = m;
  phys_.d = d;
  style_ = style;
  ++model_builds_;
  n_sub_steps_ = std::max(1, static_cast<int>(std::lround(task_->control_timestep() / m->opt.timestep)));
  task_->bind(m);
  mj_forward(m, d);
}

void Env::restyle(const VisualStyle& style) {
  const auto changed = restyle_model(phys_.m, style_, style);
  if (!changed) {
    compile(style);
    return;
  }
  style_ = style;
  if (renderer_) {
    for (int texid : *changed) renderer_->upload_texture(phys_.m, texid);
  }
}

int Env::action_dim() const { return controller_->action_dim(phys_.m); }

void Env::set_hook(std::unique_ptr<VisualHook> hook) {
  hook_ = std::move(hook);
  need_reset_ = true;
}

const TimeStep& Env::reset(uint64_t seed) {
  rng_.reseed(seed);
  if (hook_) hook_->reseed(mix64(seed ^ 0x6869646fULL));
  return reset();
}

const TimeStep& Env::reset() {
  if (hook_) {
    if (auto s = hook_->episode_style(cfg_.style); s && *s != style_) restyle(*s);
  }
  mj_resetData(phys_.m, phys_.d);
  phys_.forward_without_actuation();
  task_->initialize_episode(phys_, rng_);
  phys_.forward_without_actuation();
  if (hook_) hook_->on_reset(phys_);
  control_count_ = 0;
  need_reset_ = false;
  ts_.reward = 0.0;
  ts_.discount = 1.0;
  ts_.is_first = true;
  ts_.is_last = false;
  ts_.is_terminal = false;
  ts_.agent_step = 0;
  observe_and_render();
  return ts_;
}

const TimeStep& Env::step(const float* action) {
  if (need_reset_) return reset();
  action_.resize(action_dim());
  for (size_t i = 0; i < action_.size(); ++i) {
    const float a = std::isfinite(action[i]) ? action[i] : 0.0f;
    action_[i] = std::clamp(a, -1.0f, 1.0f);
  }
  double reward = 0.0;
  bool last = false, terminal = false;
  for (int r = 0; r < cfg_.action_repeat; ++r) {
    controller_->apply_action(phys_, action_.data());
    controller_->advance(phys_, n_sub_steps_);
    ++control_count_;
    if (hook_) hook_->on_control_step(phys_, control_count_);
    reward += task_->reward(phys_);
    terminal = task_->terminated(phys_);
    if (terminal || control_count_ >= time_limit_) {
      last = true;
      break;
    }
  }
  ts_.reward = reward;
  ts_.discount = terminal ? 0.0 : 1.0;
  ts_.is_first = false;
  ts_.is_last = last;
  ts_.is_terminal = terminal;
  ts_.agent_step += 1;
  need_reset_ = last;
  observe_and_render();
  return ts_;
}

void Env::render_now() {
  if (!renderer_) return;
  const bool seg = cfg_.segmentation || (hook_ && hook_->wants_segmentation());
  ts_.image.resize(static_cast<size_t>(cfg_.width) * cfg_.height * 3);
  if (seg) ts_.segmentation.resize(static_cast<size_t>(cfg_.width) * cfg_.height);
  if (hook_) hook_->before_render(phys_, *renderer_);
  renderer_->render(phys_.m, phys_.d, cfg_.camera, ts_.image.data(), seg ? ts_.segmentation.data() : nullptr);
  if (hook_)
    hook_->composite(phys_, ts_.image.data(), seg ? ts_.segmentation.data() : nullptr, cfg_.width, cfg_.height,
                     ts_.agent_step);
}

void Env::observe_and_render() {
  task_->observe(phys_, ts_.obs);
  ts_.success = traits_.has_success ? static_cast<int8_t>(task_->success(phys_)) : int8_t{-1};
  render_now();
}

}  // namespace hrssm::env
