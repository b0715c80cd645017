#include "api/acting_run.h"

#include <filesystem>

#include "common/error.h"
#include "common/run_dir.h"
#include "hrssm/env.h"
#include "hrssm/version.h"
#include "train/checkpoint.h"
#include "world/world_config.h"

namespace hrssm::api {
namespace {

namespace fs = std::filesystem;

// The meta of a policy: what it came from and the sizes a caller needs before the first act().
nlohmann::json policy_meta(const Config& config, agent::Agent& agent, const nlohmann::json& counters) {
  const int64_t size = world::image_size(config);
  nlohmann::json meta;
  meta["policy_format"] = kPolicyFormat;
  meta["hrssm_version"] = version();
  meta["agent"] = agent.name();
  meta["task"] = config.get<std::string>("task");
  meta["action_dim"] = agent.action_dim();
  meta["height"] = size;
  meta["width"] = size;
  meta["frames"] = counters.value("frames", int64_t{0});
  meta["gradient_steps"] = counters.value("gradient_steps", int64_t{0});
  return meta;
}

void check_policy_format(const std::string& path, const nlohmann::json& meta) {
  if (!meta.contains("policy_format"))
    throw UsageError("'" + path + "' is a training checkpoint, not an exported policy: load its run directory, "
                     "or write a policy file with `hrssm export --logdir RUN --out FILE`");
  const int format = meta.at("policy_format").get<int>();
  if (format > kPolicyFormat)
    throw UsageError("policy file '" + path + "' has format " + std::to_string(format) + "; this hrssm (" +
                     version() + ") reads formats up to " + std::to_string(kPolicyFormat) +
                     " (a newer hrssm wrote it)");
  if (format < 1) throw UsageError("policy file '" + path + "' has the invalid format " + std::to_string(format));
}

}  // namespace

torch::Device resolve_device(const std::string& device) {
  if (device == "auto") return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
  if (device == "cpu") return torch::kCPU;
  if (device == "cuda" || device.rfind("cuda:", 0) == 0) {
    if (!torch::cuda::is_available()) throw UsageError("device " + device + ": no CUDA device is available");
    try {
      return torch::Device(device);
    } catch (const std::exception&) {
      throw UsageError("device " + device + " is not a valid device");
    }
  }
  throw UsageError("device must be auto, cpu, cuda or cuda:N, not '" + device + "'");
}

std::vector<std::pair<std::string, torch::nn::Module*>> acting_modules(agent::Agent& agent) {
  return {{"encoder", agent.world_model().encoder.get()},
          {"rssm", agent.world_model().rssm.get()},
          {"actor", agent.behavior()->actor.get()}};
}

ActingRun load_run_dir(const std::string& logdir, const torch::Device& device, const std::string& chosen) {
  const fs::path config_path = fs::path(logdir) / kRunConfigFile;
  const fs::path checkpoint = chosen.empty() ? fs::path(logdir) / kRunCheckpointFile : fs::path(chosen);
  if (!fs::exists(config_path)) throw UsageError("run directory '" + logdir + "' has no " + kRunConfigFile);
  if (!fs::exists(checkpoint))
    throw UsageError("run directory '" + logdir + "' has no " +
                     (chosen.empty() ? std::string(kRunCheckpointFile) : checkpoint.string()));
  ActingRun run;
  run.config = Config::from_yaml_file(config_path.string());
  const std::string task = run.config.get<std::string>("task");
  run.agent = agent::make_agent(run.config, task_action_spec(task).dim, device);
  train::CheckpointParts parts;
  parts.modules = run.agent->checkpoint_modules();  // the optimisers' state is not needed to act
  const nlohmann::json counters = train::load_checkpoint(checkpoint.string(), parts, device);
  run.meta = policy_meta(run.config, *run.agent, counters);
  return run;
}

ActingRun untrained_acting_run(const Config& config, const torch::Device& device) {
  ActingRun run;
  run.config = config;
  run.agent = agent::make_agent(config, task_action_spec(config.get<std::string>("task")).dim, device);
  run.meta = policy_meta(config, *run.agent, nlohmann::json::object());
  return run;
}

ActingRun load_policy_file(const std::string& path, const torch::Device& device) {
  // The meta first (it holds the config the networks are built from); this also checks the
  // file's frame and checksum.
  nlohmann::json meta = train::load_checkpoint(path, {}, torch::kCPU);
  check_policy_format(path, meta);
  ActingRun run;
  run.config = Config::from_yaml_text(meta.at("config").get<std::string>());
  run.agent = agent::make_agent(run.config, meta.at("action_dim").get<int64_t>(), device);
  train::CheckpointParts parts;
  parts.modules = acting_modules(*run.agent);
  train::load_checkpoint(path, parts, device);
  meta.erase("config");
  run.meta = std::move(meta);
  return run;
}

ActingRun load_acting_run(const std::string& path, const torch::Device& device) {
  if (fs::is_directory(path)) return load_run_dir(path, device);
  if (!fs::exists(path)) throw UsageError("policy '" + path + "' does not exist (a run directory or an exported file)");
  return load_policy_file(path, device);
}

void write_policy_file(const std::string& path, ActingRun& run, int format) {
  nlohmann::json meta = run.meta;
  meta["policy_format"] = format;
  meta["config"] = run.config.to_yaml();
  train::CheckpointParts parts;
  parts.modules = acting_modules(*run.agent);
  train::save_checkpoint(path, parts, meta);
}

nlohmann::json export_policy(const std::string& logdir, const std::string& out, const std::string& checkpoint) {
  if (!fs::is_directory(logdir)) throw UsageError("--logdir '" + logdir + "' is not a directory");
  ActingRun run = load_run_dir(logdir, torch::kCPU, checkpoint);
  write_policy_file(out, run, kPolicyFormat);
  nlohmann::json j = run.meta;
  j["policy"] = out;
  j["bytes"] = fs::file_size(out);
  return j;
}

}  // namespace hrssm::api
