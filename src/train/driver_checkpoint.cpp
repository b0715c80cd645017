// Driver checkpoints: <logdir>/checkpoint.pt (models, optimisers, counters, RNG states; atomic)
// and the replay in one folder, <logdir>/replay_store (replay/replay.h): each checkpoint adds the
// chunk files of the steps stored since the last one and an index, index_<slot>.json, written to
// the slot the current checkpoint does NOT name; then the checkpoint (naming the new slot)
// replaces the old one, and only then are the files that the new index does not name deleted.
// A save never rewrites a file an index names, so a crash at any point leaves a consistent
// checkpoint + replay pair. Logdirs of the earlier layout (the whole replay in
// <logdir>/replay_<slot>, rewritten by every checkpoint) resume; their next checkpoint writes
// the store and removes the old folders.
//
// With several ranks (data parallelism) every rank writes its replay shard into
// <logdir>/replay/rank-<r>/store and its own state (counters that differ between ranks, RNG
// states) into <logdir>/replay/rank-<r>/ for the new slot; after a barrier rank 0 writes
// checkpoint.pt (models and optimisers are the same on all ranks) naming that slot and the world
// size; after a second barrier every rank drops what the old slot alone named. A crash anywhere
// leaves checkpoint.pt naming a slot that every rank has complete.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include "common/error.h"
#include "common/run_dir.h"
#include "nn/generator.h"
#include "train/checkpoint.h"
#include "train/driver.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

nlohmann::json torch_rng_to_json(const torch::Device& device) {
  at::Generator gen = nn::default_generator(device);
  std::lock_guard<std::mutex> lock(gen.mutex());
  const torch::Tensor state = gen.get_state().contiguous();
  const uint8_t* p = state.data_ptr<uint8_t>();
  return std::vector<uint8_t>(p, p + state.numel());
}

void torch_rng_from_json(const nlohmann::json& j, const torch::Device& device) {
  const auto bytes = j.get<std::vector<uint8_t>>();
  torch::Tensor state = torch::empty({static_cast<int64_t>(bytes.size())}, torch::kUInt8);
  std::copy(bytes.begin(), bytes.end(), state.data_ptr<uint8_t>());
  at::Generator gen = nn::default_generator(device);
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(state);
}

std::string slot_dir(const std::string& logdir, int slot) {
  return (fs::path(logdir) / kRunReplaySlotDirs[slot]).string();
}

// checkpoint.pt's "replay_layout" for the one-folder layout; absent in checkpoints of the old one.
constexpr const char* kStoreLayout = "store";

std::string store_index(int slot) { return "index_" + std::to_string(slot) + ".json"; }

using OptimizerOptions = std::vector<std::vector<std::unique_ptr<torch::optim::OptimizerOptions>>>;

OptimizerOptions optimizer_options(const CheckpointParts& parts) {
  OptimizerOptions out;
  for (const auto& named : parts.optimizers) {
    out.emplace_back();
    for (auto& group : named.second->param_groups()) out.back().push_back(group.options().clone());
  }
  return out;
}

void set_optimizer_options(const CheckpointParts& parts, OptimizerOptions options) {
  for (size_t k = 0; k < parts.optimizers.size(); ++k) {
    auto& groups = parts.optimizers[k].second->param_groups();
    for (size_t g = 0; g < groups.size() && g < options[k].size(); ++g) groups[g].set_options(std::move(options[k][g]));
  }
}

// The loss scales of precision 16 (nn/grad_scaler.h) by optimiser name; {} without them.
nlohmann::json grad_scalers_to_json(agent::Agent& agent) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, scaler] : agent.grad_scalers()) out[name] = scaler->to_json();
  return out;
}

// A checkpoint without a scale (one of a precision 32 run) leaves the initial one.
void grad_scalers_from_json(const nlohmann::json& j, agent::Agent& agent) {
  for (const auto& [name, scaler] : agent.grad_scalers())
    if (j.contains(name)) scaler->load_json(j.at(name));
}

}  // namespace

CheckpointParts checkpoint_parts(agent::Agent& agent) {
  CheckpointParts parts;
  parts.modules = agent.checkpoint_modules();
  parts.optimizers = agent.checkpoint_optimizers();
  return parts;
}

std::string Driver::checkpoint_path() const { return (fs::path(options_.logdir) / "checkpoint.pt").string(); }

std::string Driver::replay_dir(int slot) const {
  if (options_.world_size == 1) return slot_dir(options_.logdir, slot);
  return (fs::path(options_.logdir) / "replay" / ("rank-" + std::to_string(options_.rank)) / kRunReplaySlotDirs[slot])
      .string();
}

std::string Driver::replay_store_dir() const {
  if (options_.world_size == 1) return (fs::path(options_.logdir) / kRunReplayStoreDir).string();
  return (fs::path(options_.logdir) / "replay" / ("rank-" + std::to_string(options_.rank)) / "store").string();
}

std::string Driver::rank_state_path(int slot) const {
  return (fs::path(options_.logdir) / "replay" / ("rank-" + std::to_string(options_.rank)) /
          ("state_" + std::to_string(slot) + ".json"))
      .string();
}

void Driver::save_checkpoint() {
  const int slot = 1 - replay_slot_;
  const std::string store = replay_store_dir();
  // A failed save (disk full) removes its own files; the current checkpoint's index is intact.
  const replay::SaveResult saved = replay_->save(store, store_index(slot));
  nlohmann::json meta = counters_meta();
  meta["checkpoints"] = counters_.checkpoints + 1;
  kept_budgets_.to_meta(meta);
  meta["next_eval_frames"] = next_eval_frames_;
  meta["next_checkpoint_frames"] = next_checkpoint_frames_;
  meta["should_train"] = {should_train_.anchored(), should_train_.last()};
  meta["should_log"] = {should_log_.anchored(), should_log_.last()};
  meta["replay_slot"] = slot;
  meta["replay_layout"] = kStoreLayout;
  meta["replay_steps"] = saved.steps;  // what a resume must find in that slot
  meta["rng_driver"] = rng_to_json(rng_);
  meta["rng_replay"] = rng_to_json(replay_->rng());
  meta["rng_torch"] = torch_rng_to_json(agent_.device());
  if (Rng* mask_rng = agent_.world_model().host_rng()) meta["rng_world_model"] = rng_to_json(*mask_rng);
  if (options_.world_size > 1) {
    // This rank's own part, then wait until every rank has its part on disk.
    nlohmann::json mine;
    for (const char* key : {"policy_steps", "train_episodes", "replay_steps", "rng_driver", "rng_replay", "rng_torch",
                            "rng_world_model"})
      if (meta.contains(key)) mine[key] = meta[key];
    mine["rank"] = options_.rank;
    atomic_write_text(rank_state_path(slot), mine.dump());
    meta["world_size"] = options_.world_size;
  }
  collective_->barrier();
  if (options_.rank == 0) save_checkpoint_file(meta);
  collective_->barrier();  // checkpoint.pt names the new slot before anyone drops the old one
  ++counters_.checkpoints;
  replay_slot_ = slot;
  replay::Replay::remove_unnamed_files(store, saved);
  for (int old : {0, 1}) fs::remove_all(replay_dir(old));  // the earlier layout's folders, once resumed
  if (options_.world_size > 1) fs::remove(rank_state_path(1 - slot));
}

nlohmann::json Driver::counters_meta() const {
  nlohmann::json meta;
  meta["policy_steps"] = counters_.policy_steps;
  meta["gradient_steps"] = counters_.gradient_steps;
  meta["train_episodes"] = counters_.train_episodes;
  meta["evaluations"] = counters_.evaluations;
  meta["checkpoints"] = counters_.checkpoints;
  meta["resumes"] = counters_.resumes;
  meta["pretrained"] = counters_.pretrained;
  meta["nonfinite_steps"] = counters_.nonfinite_steps;
  meta["frames"] = frames();
  meta["behavior_updates"] = agent_.behavior_updates();
  meta["agent"] = agent_.name();
  if (const nlohmann::json scalers = grad_scalers_to_json(agent_); !scalers.empty()) meta["grad_scalers"] = scalers;
  return meta;
}

void Driver::save_checkpoint_file(const nlohmann::json& meta) {
  train::save_checkpoint(checkpoint_path(), checkpoint_parts(agent_), meta);
}

void Driver::keep_due_checkpoints() {
  for (int64_t budget : kept_budgets_.due(frames())) {
    if (options_.rank == 0) save_kept_checkpoint(budget);  // the ranks' networks are the same
    kept_budgets_.kept(budget);
  }
}

void Driver::save_kept_checkpoint(int64_t budget) {
  // No replay and no resume state: these files are read by eval, probe, saliency and export.
  nlohmann::json meta = counters_meta();
  meta["kept_budget"] = budget;
  const std::string path = kept_checkpoint_path(options_.logdir, budget);
  fs::create_directories(fs::path(path).parent_path());
  train::save_checkpoint(path, checkpoint_parts(agent_), meta);
  if (options_.progress)
    std::fprintf(stderr, "hrssm train: kept %s (%lld frames, %lld gradient steps)\n", path.c_str(),
                 static_cast<long long>(frames()), static_cast<long long>(counters_.gradient_steps));
}

bool Driver::load_checkpoint() {
  if (!fs::exists(checkpoint_path())) return false;
  const CheckpointParts parts = checkpoint_parts(agent_);
  // The archive restores the optimisers' options too (learning rate, eps); a resume trains with
  // the config's, e.g. lower rates after a divergence.
  OptimizerOptions configured = optimizer_options(parts);
  nlohmann::json meta = train::load_checkpoint(checkpoint_path(), parts, agent_.device());
  set_optimizer_options(parts, std::move(configured));
  if (meta.value("agent", agent_.name()) != agent_.name())
    throw UsageError("logdir '" + options_.logdir + "' holds a checkpoint of agent '" +
                     meta["agent"].get<std::string>() + "', not '" + agent_.name() + "'");
  // Absent from checkpoints of single-process runs, which are world size 1.
  const int saved_world = meta.value("world_size", 1);
  if (saved_world != options_.world_size)
    throw UsageError("logdir '" + options_.logdir + "' was trained with " + std::to_string(saved_world) +
                     " rank(s), not " + std::to_string(options_.world_size) +
                     ": each rank's replay shard and counters belong to that layout; resume it with the same "
                     "world size (--nproc " + std::to_string(saved_world) + ", or WORLD_SIZE=" +
                     std::to_string(saved_world) + ")");
  if (options_.world_size > 1) {
    // This rank's own counters and RNG states replace rank 0's in the meta.
    const int slot = meta.at("replay_slot").get<int>();
    const std::string path = rank_state_path(slot);
    std::ifstream in(path);
    if (!in)
      throw UsageError("rank " + std::to_string(options_.rank) + " of the run in '" + options_.logdir +
                       "' has no state file " + path + " (its replay shard is missing)");
    const nlohmann::json mine = nlohmann::json::parse(in);
    if (mine.at("policy_steps") != meta.at("policy_steps"))
      throw UsageError(path + " is of another checkpoint than " + checkpoint_path() + " (policy steps differ)");
    for (const auto& [key, value] : mine.items()) meta[key] = value;
    if (!mine.contains("rng_world_model")) meta.erase("rng_world_model");
  }
  counters_.policy_steps = meta.at("policy_steps").get<int64_t>();
  counters_.gradient_steps = meta.at("gradient_steps").get<int64_t>();
  counters_.train_episodes = meta.at("train_episodes").get<int64_t>();
  counters_.evaluations = meta.at("evaluations").get<int64_t>();
  counters_.checkpoints = meta.at("checkpoints").get<int64_t>();
  counters_.resumes = meta.at("resumes").get<int64_t>();
  counters_.pretrained = meta.at("pretrained").get<bool>();
  counters_.nonfinite_steps = meta.value("nonfinite_steps", int64_t{0});  // absent before the NaN guard
  next_eval_frames_ = meta.at("next_eval_frames").get<int64_t>();
  next_checkpoint_frames_ = meta.at("next_checkpoint_frames").get<int64_t>();
  should_train_.restore(meta.at("should_train")[0].get<bool>(), meta.at("should_train")[1].get<double>());
  should_log_.restore(meta.at("should_log")[0].get<bool>(), meta.at("should_log")[1].get<double>());
  agent_.set_behavior_updates(meta.at("behavior_updates").get<int64_t>());
  grad_scalers_from_json(meta.value("grad_scalers", nlohmann::json::object()), agent_);
  replay_slot_ = meta.at("replay_slot").get<int>();
  try {
    // replay_steps is absent from checkpoints written before it was recorded.
    const int64_t steps = meta.value("replay_steps", int64_t{-1});
    if (meta.value("replay_layout", "") == kStoreLayout)
      replay_->load(replay_store_dir(), steps, store_index(replay_slot_));
    else
      replay_->load(replay_dir(replay_slot_), steps);
  } catch (const UsageError& e) {
    if (!options_.allow_replay_reset)
      throw UsageError(std::string(e.what()) +
                       "\nthe checkpoint itself is intact: add --allow-replay-reset to resume from it with an empty "
                       "replay (weights, optimisers and counters are kept; random-action prefill runs again)");
    std::fprintf(stderr, "hrssm train: warning: %s; resuming from the checkpoint with an empty replay\n", e.what());
    prefill_until_ = counters_.policy_steps + (options_.prefill + options_.world_size - 1) / options_.world_size;
  }
  missed_on_resume_ = kept_budgets_.resume(meta, frames(), options_.logdir);
  rng_from_json(meta.at("rng_driver"), rng_);
  rng_from_json(meta.at("rng_replay"), replay_->rng());
  torch_rng_from_json(meta.at("rng_torch"), agent_.device());
  if (Rng* mask_rng = agent_.world_model().host_rng(); mask_rng && meta.contains("rng_world_model"))
    rng_from_json(meta.at("rng_world_model"), *mask_rng);
  return true;
}

}  // namespace hrssm::train
