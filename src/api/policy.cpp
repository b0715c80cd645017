// hrssm::Policy (include/hrssm/policy.h) over the agent's own acting step, Agent::policy, so an
// exported policy acts exactly as `hrssm eval` does with the run's checkpoint.
#include "hrssm/policy.h"

#include <algorithm>
#include <cstring>

#include "api/acting_run.h"
#include "common/error.h"
#include "common/process_tuning.h"
#include "distract/spec.h"
#include "envapi/pools.h"

namespace hrssm {

struct Policy::Impl {
  api::ActingRun run;
  agent::PolicyState state;
  bool sample = false;
  int action_dim = 0, height = 0, width = 0;
  std::string agent, task;
  EnvOptions env;
};

Policy::Policy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Policy::~Policy() = default;
Policy::Policy(Policy&&) noexcept = default;
Policy& Policy::operator=(Policy&&) noexcept = default;

Policy load_policy(const std::string& path, const PolicyOptions& options) {
  if (options.threads < 0) throw UsageError("PolicyOptions::threads must be >= 0, got " + std::to_string(options.threads));
  if (options.threads > 0) {
    // As the program does (common/process_tuning.h): a pthread OpenBLAS pool next to LibTorch's
    // OpenMP pool makes small matrix products slower on small machines, and glibc's adaptive
    // mmap threshold re-faults the step's buffers (docs/changelog.md, "Acting latency").
    tune_allocator();
    configure_blas_threads();
    torch::set_num_threads(options.threads);
  }
  auto impl = std::make_unique<Policy::Impl>();
  try {
    impl->run = api::load_acting_run(path, api::resolve_device(options.device));
  } catch (const UsageError& e) {
    throw UsageError(std::string("cannot load the policy: ") + e.what());
  }
  const nlohmann::json& meta = impl->run.meta;
  impl->sample = options.sample;
  impl->action_dim = meta.at("action_dim").get<int>();
  impl->height = meta.at("height").get<int>();
  impl->width = meta.at("width").get<int>();
  impl->agent = meta.at("agent").get<std::string>();
  impl->task = meta.at("task").get<std::string>();
  const Config& config = impl->run.config;
  impl->env = envapi::public_options(envapi::run_env_config(config), distract::distractions_from_config(config).eval);
  return Policy(std::move(impl));
}

void Policy::reset() { impl_->state = {}; }

void Policy::act(const uint8_t* frames, int n, const uint8_t* is_first, float* actions) {
  Impl& s = *impl_;
  if (n < 1) throw UsageError("Policy::act needs at least 1 frame, got " + std::to_string(n));
  if (!s.state.empty() && s.state.action.size(0) != n)
    throw UsageError("Policy::act got " + std::to_string(n) + " frames after steps of " +
                     std::to_string(s.state.action.size(0)) + "; call reset() to change the batch size");
  // from_blob only views the caller's buffers: Agent::policy copies them (to the device, to float).
  const torch::Tensor image =
      torch::from_blob(const_cast<uint8_t*>(frames), {n, s.height, s.width, 3}, torch::kUInt8);
  const torch::Tensor first =
      is_first ? torch::from_blob(const_cast<uint8_t*>(is_first), {n}, torch::kUInt8)
               : (s.state.empty() ? torch::ones({n}, torch::kUInt8) : torch::zeros({n}, torch::kUInt8));
  const torch::Tensor a =
      s.run.agent->policy(image, first, s.state, s.sample).to(torch::kCPU, torch::kFloat32).contiguous();
  std::memcpy(actions, a.data_ptr<float>(), sizeof(float) * static_cast<size_t>(n) * s.action_dim);
}

std::vector<float> Policy::act(const uint8_t* frames, int n, const uint8_t* is_first) {
  std::vector<float> actions(static_cast<size_t>(std::max(n, 0)) * impl_->action_dim);
  act(frames, n, is_first, actions.data());
  return actions;
}

void Policy::seed_torch_generator(uint64_t seed) { torch::manual_seed(seed); }

int Policy::action_dim() const { return impl_->action_dim; }
int Policy::height() const { return impl_->height; }
int Policy::width() const { return impl_->width; }
const std::string& Policy::agent() const { return impl_->agent; }
const std::string& Policy::task() const { return impl_->task; }
uint64_t Policy::run_seed() const { return static_cast<uint64_t>(impl_->run.config.get<int64_t>("seed")); }
EnvOptions Policy::env_options() const { return impl_->env; }
std::string Policy::info_json() const { return impl_->run.meta.dump(); }

}  // namespace hrssm
