// hrssm::EnvPool (include/hrssm/env.h): the public face of env::EnvPool.
#include "hrssm/env.h"

#include "env/task.h"
#include "envapi/pools.h"
#include "hrssm/version.h"

namespace hrssm {

namespace {
#define HRSSM_STR2(x) #x
#define HRSSM_STR(x) HRSSM_STR2(x)
constexpr const char* kVersion =
    HRSSM_STR(HRSSM_VERSION_MAJOR) "." HRSSM_STR(HRSSM_VERSION_MINOR) "." HRSSM_STR(HRSSM_VERSION_PATCH);
}  // namespace

const char* version() { return kVersion; }

std::vector<std::string> task_names() { return env::task_names(); }

ActionSpec task_action_spec(const std::string& task) {
  env::EnvConfig cfg;
  cfg.render = false;
  env::Env e(env::make_task(task), cfg, 0);
  ActionSpec spec;
  spec.dim = e.action_dim();
  return spec;
}

struct EnvPool::Impl {
  std::string task;
  env::EnvConfig cfg;
  distract::DistractionSpec spec;
  uint64_t seed = 0;
  std::unique_ptr<env::EnvPool> pool;
};

EnvPool::EnvPool(const std::string& task, const EnvOptions& options, int num_envs, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  impl_->task = env::canonical_task_name(task);
  impl_->cfg = envapi::env_config(options, impl_->task);
  impl_->spec = envapi::distraction_spec(options);
  impl_->seed = seed;
  impl_->pool = envapi::make_pool(impl_->task, impl_->cfg, impl_->spec, seed, "eval", num_envs, options.threads);
}

EnvPool::~EnvPool() = default;
EnvPool::EnvPool(EnvPool&&) noexcept = default;
EnvPool& EnvPool::operator=(EnvPool&&) noexcept = default;

int EnvPool::size() const { return impl_->pool->size(); }
const std::string& EnvPool::task() const { return impl_->task; }

ActionSpec EnvPool::action_spec() const {
  ActionSpec spec;
  spec.dim = impl_->pool->action_dim();
  return spec;
}

ObservationSpec EnvPool::observation_spec() const {
  ObservationSpec spec;
  spec.height = impl_->cfg.height;
  spec.width = impl_->cfg.width;
  spec.state_dim = impl_->pool->obs_dim();
  return spec;
}

void EnvPool::reset() { impl_->pool->reset_all(); }
void EnvPool::reset(int i) { impl_->pool->reset(i); }
void EnvPool::step(const float* actions) { impl_->pool->step(actions); }

const std::vector<uint8_t>& EnvPool::images() const { return impl_->pool->images(); }
const std::vector<float>& EnvPool::rewards() const { return impl_->pool->rewards(); }
const std::vector<float>& EnvPool::discounts() const { return impl_->pool->discounts(); }
const std::vector<uint8_t>& EnvPool::is_first() const { return impl_->pool->is_first(); }
const std::vector<uint8_t>& EnvPool::is_last() const { return impl_->pool->is_last(); }
const std::vector<uint8_t>& EnvPool::is_terminal() const { return impl_->pool->is_terminal(); }
const std::vector<double>& EnvPool::states() const { return impl_->pool->obs(); }

}  // namespace hrssm
