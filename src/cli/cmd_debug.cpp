// `hrssm debug run-state --logdir D`: loads a run's checkpoint and the replay it names exactly as a
// resume would, and prints the counters as JSON (used by the crash tests, scripts/chaos.sh).
//
// `hrssm debug dump-step`: one gradient step of an agent on one batch, with everything written
// out as .npy files plus a JSON index, for parity checks against the Python reference.
//
//   <out>/index.json              agent, preset, seed, task, shapes/dtypes of every array, losses
//   <out>/<name>.npy              one file per array; '/' in a name becomes "__" in the file name
//
// Arrays: input batch (batch/*), cube mask (mask), the random draws of the step (every sampled
// one-hot latent in post/prior/raw/imagination, the imagined raw actions), all named parameters
// before and after the step (params_before/*, params_after/*), intermediates (embeddings,
// features of both branches, projections, the bisimulation matrices, imagined states, rewards,
// continues, values, lambda returns, weights) and every loss term (loss/*).
//
// `--nproc N` runs the step data-parallel on N ranks (launched here on 127.0.0.1, or by torchrun
// with its variables), each with the same seed and the same batch: the check that
// ranks with identical data reproduce the single process. Ranks > 0 zero their parameters before
// rank 0's are broadcast, so a tensor the broadcast missed shows up; rank 0 writes the dump, and
// the index says whether every rank ended with the same parameters (a checksum all-gather).
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "agent/lambda_return.h"
#include "cli/command.h"
#include "cli/launch.h"
#include "cli/run_setup.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/rng.h"
#include "dist/group.h"
#include "env/task.h"
#include "envapi/pools.h"
#include "io/npy.h"
#include "nn/generator.h"
#include "common/config.h"
#include "train/driver.h"
#include "world/world_model.h"

namespace hrssm::cli {
namespace {

struct DumpOptions {
  std::string agent = "hrssm";
  std::vector<std::string> presets;
  std::string task;  // "" = the config's task
  uint64_t seed = 0;
  std::string out;
  bool synthetic = false;
  int nproc = 1;  // data-parallel ranks, each with the same batch
  std::vector<std::string> sets;
  ConfigFlags flags;  // --device --threads (default here: cpu, for bitwise-comparable dumps)
};

// Collects named tensors and writes them as .npy files with an index. An empty dir writes
// nothing (the ranks > 0 of a data-parallel dump).
class Dumper {
 public:
  explicit Dumper(std::string dir) : dir_(std::move(dir)) {
    if (!dir_.empty()) std::filesystem::create_directories(dir_);
  }

  void add(const std::string& name, const torch::Tensor& t) {
    if (!t.defined() || dir_.empty()) return;
    torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
    io::NpyDtype dtype;
    switch (c.scalar_type()) {
      case torch::kFloat32: dtype = io::NpyDtype::F4; break;
      case torch::kFloat64: dtype = io::NpyDtype::F8; break;
      case torch::kUInt8: dtype = io::NpyDtype::U1; break;
      case torch::kBool: dtype = io::NpyDtype::B1; break;
      case torch::kInt32: dtype = io::NpyDtype::I4; break;
      case torch::kInt64: dtype = io::NpyDtype::I8; break;
      default:
        c = c.to(torch::kFloat32);
        dtype = io::NpyDtype::F4;
    }
    std::string file = name;
    for (size_t p = file.find('/'); p != std::string::npos; p = file.find('/')) file.replace(p, 1, "__");
    file += ".npy";
    const std::vector<int64_t> shape(c.sizes().begin(), c.sizes().end());
    io::write_npy(dir_ + "/" + file, dtype, shape, c.data_ptr());
    index_[name] = {{"file", file}, {"dtype", io::npy_descr(dtype)}, {"shape", shape}};
  }

  void add_state(const std::string& prefix, const world::State& s) {
    add(prefix + "/stoch", s.stoch);
    add(prefix + "/deter", s.deter);
    add(prefix + "/logit", s.logit);
  }

  void add_parameters(const std::string& prefix, const torch::nn::Module& m) {
    for (const auto& p : m.named_parameters(/*recurse=*/true)) add(prefix + "/" + p.key(), p.value());
    for (const auto& b : m.named_buffers(/*recurse=*/true)) add(prefix + "/" + b.key(), b.value());
  }

  void add_metrics(const world::Metrics& m) {
    for (const auto& [k, v] : m) {
      add("loss/" + k, v);
      losses_[k] = v.detach().to(torch::kCPU).item<double>();
    }
  }

  const nlohmann::json& losses() const { return losses_; }

  void write_index(nlohmann::json meta) const {
    if (dir_.empty()) return;
    meta["arrays"] = index_;
    meta["losses"] = losses_;
    std::ofstream f(dir_ + "/index.json");
    if (!f) throw UsageError("cannot write '" + dir_ + "/index.json'");
    f << meta.dump(1) << '\n';
  }

 private:
  std::string dir_;
  nlohmann::json index_ = nlohmann::json::object();
  nlohmann::json losses_ = nlohmann::json::object();
};

// B envs of the task from their resets, T - 1 uniform random actions each (docs/spec.md §2 layout:
// index t holds o_t, the action that led to it, the reward received on arriving).
world::Batch task_batch(const Config& config, int64_t B, int64_t T, uint64_t seed) {
  auto pool = make_env_pool(config, distract::DistractionSpec{}, "dump", static_cast<int>(B));
  const int64_t A = pool->action_dim();
  const int64_t bytes = pool->image_bytes();
  const int64_t side = static_cast<int64_t>(std::lround(std::sqrt(bytes / 3.0)));
  torch::Tensor image = torch::empty({T, B, bytes}, torch::kUInt8);
  torch::Tensor action = torch::zeros({T, B, A});
  torch::Tensor reward = torch::zeros({T, B});
  torch::Tensor first = torch::zeros({T, B}, torch::kBool);
  torch::Tensor terminal = torch::zeros({T, B}, torch::kBool);
  Rng policy = Rng(seed).fork("dump_policy");
  std::vector<float> a(static_cast<size_t>(B * A), 0.0f);
  pool->reset_all();
  for (int64_t t = 0; t < T; ++t) {
    if (t > 0) {
      for (auto& v : a) v = static_cast<float>(policy.uniform(-1.0, 1.0));
      pool->step(a.data());
      action[t].copy_(torch::from_blob(a.data(), {B, A}, torch::kFloat32));
    }
    image[t].copy_(torch::from_blob(const_cast<uint8_t*>(pool->images().data()), {B, bytes}, torch::kUInt8));
    reward[t].copy_(torch::from_blob(const_cast<float*>(pool->rewards().data()), {B}, torch::kFloat32));
    for (int64_t b = 0; b < B; ++b) {
      first[t][b] = t == 0 || pool->is_first()[static_cast<size_t>(b)] != 0;
      terminal[t][b] = pool->is_terminal()[static_cast<size_t>(b)] != 0;
    }
  }
  world::Batch out;
  out.image = image.view({T, B, side, side, 3}).transpose(0, 1).contiguous();
  out.is_first = first.transpose(0, 1).contiguous();
  out.action = action.transpose(0, 1).masked_fill(out.is_first.unsqueeze(-1), 0.0).contiguous();
  out.reward = reward.transpose(0, 1).masked_fill(out.is_first, 0.0).contiguous();
  out.is_terminal = terminal.transpose(0, 1).contiguous();
  return out;
}

// The world-model step: its intermediates (written before the update), then the update.
world::TrainResult dump_world_model_step(Dumper& d, world::WorldModel& model, const world::ModelInput& input) {
  world::Step s = model.compute_loss(input);
  for (const auto& [name, tensor] : s.arrays()) d.add(name, tensor);
  std::vector<std::string> nonfinite = model.optimize(s);
  return {std::move(s.start), std::move(s.metrics), std::move(nonfinite)};
}

// The imagination of the actor-critic step, recomputed with the same generator state the
// step's own imagination starts from (checked against ActorCritic::imagine).
bool dump_imagination(Dumper& d, agent::Agent& agent, const world::State& start) {
  world::WorldModel& model = agent.world_model();
  agent::ActorCritic& ac = agent.behavior();
  const world::State s0 = start.flatten_batch(start.deter.dim() - 2);
  const nn::GeneratorSnapshot snap;  // torch's CPU generator: the steps below are replayed from it
  torch::NoGradGuard no_grad;
  // Replica of the imagination loop, keeping the raw (unscaled) actor samples.
  std::vector<world::State> states{s0};
  std::vector<torch::Tensor> raw_actions, means, stds;
  const int64_t horizon = ac->options().behavior.horizon;
  for (int64_t k = 0; k < horizon; ++k) {
    const nn::ActorNormal pi = ac->actor->dist(world::feat(states.back()));
    raw_actions.push_back(pi.rsample());
    means.push_back(pi.mean());
    stds.push_back(pi.stddev());
    if (k + 1 < horizon) states.push_back(model.rssm->img_step(states.back(), raw_actions.back(), true));
  }
  snap.restore();
  const agent::Imagination imag = ac->imagine(model, s0, /*keep_logits=*/true);
  snap.restore();  // ActorCritic::train imagines from the same generator state
  const world::State replica = world::State::stack(states, 0);
  const world::State imagined = imag.states();
  const bool same = torch::equal(replica.stoch, imagined.stoch) && torch::equal(replica.deter, imagined.deter) &&
                    torch::equal(replica.logit, imagined.logit);
  d.add_state("imag/states", imagined);
  d.add("imag/feats", imag.feats());
  d.add("imag/actions", imag.actions);
  d.add("imag/actions_raw", torch::stack(raw_actions, 0));
  d.add("imag/actor_mean", torch::stack(means, 0));
  d.add("imag/actor_std", torch::stack(stds, 0));
  d.add("imag/entropy", imag.entropy);
  const agent::ImaginedTargets t = ac->targets(model, imag.feats());
  d.add("imag/reward", t.reward);
  d.add("imag/cont", t.cont);
  d.add("imag/value", t.value);
  d.add("imag/returns", agent::lambda_returns(t.reward, t.cont, t.value, ac->options().behavior.lambda));
  d.add("imag/weights", agent::imagination_weights(t.cont));
  return same;
}

// The sum of every parameter and buffer of the agent, in double: equal on ranks that hold the
// same tensors (the training test's check; bit-identical tensors give bit-identical sums).
double parameter_checksum(agent::Agent& agent) {
  torch::NoGradGuard no_grad;
  double sum = 0;
  for (const auto& [name, m] : agent.checkpoint_modules()) {
    for (const auto& p : m->parameters()) sum += p.to(torch::kFloat64).sum().item<double>();
    for (const auto& b : m->buffers()) sum += b.to(torch::kFloat64).sum().item<double>();
  }
  return sum;
}

// A rank of `dump-step --nproc N`: joins the group and makes this agent's tensors rank 0's. The
// other ranks zero theirs first (no random draw, so every rank's generator stays where the
// seed put it), so a tensor the broadcast missed changes their result.
std::unique_ptr<dist::Group> join_dump_group(const Config& config, const RankPlace& place, int nproc,
                                             agent::Agent& agent, const torch::Device& device) {
  if (place.world_size != nproc)
    throw UsageError("debug dump-step: --nproc " + std::to_string(nproc) + " contradicts WORLD_SIZE " +
                     std::to_string(place.world_size));
  train::DriverOptions options;
  options.world_size = nproc;
  options.backend = config.get<std::string>("dist.backend");
  options.timeout_seconds = config.get<double>("dist.timeout");
  options.connect_timeout_seconds = config.get<double>("dist.connect_timeout");
  std::unique_ptr<dist::Group> group = join_group(options, place, device);
  if (group->rank() > 0) {
    torch::NoGradGuard no_grad;
    for (const auto& [name, m] : agent.checkpoint_modules()) {
      for (auto& p : m->parameters()) p.zero_();
      for (auto& b : m->buffers()) b.zero_();
    }
  }
  agent.set_gradient_sync(group.get(), config.get<int64_t>("dist.bucket_mb") << 20);
  agent.broadcast_parameters(*group);
  return group;
}

int run(const DumpOptions& o) {
  if (o.out.empty()) throw UsageError("debug dump-step: --out is required");
  if (o.nproc < 1) throw UsageError("debug dump-step: --nproc must be at least 1, got " + std::to_string(o.nproc));
  const RankPlace place = rank_place(-1, -1, "");
  if (o.nproc > 1 && place.rank < 0) return launch_local(o.nproc);
  Config config = Config::load(o.presets, o.sets);
  config.set("device", "cpu");
  o.flags.apply(config);
  const torch::Device device = apply_run_settings(config).device;
  config.set("agent", o.agent);
  config.set("seed", static_cast<int64_t>(o.seed));
  if (!o.task.empty()) config.set("task", o.task);
  envapi::apply_task_env_defaults(config);  // the task batch plays the episodes `hrssm train` would
  const std::string task = config.get<std::string>("task");
  const int64_t B = config.get<int64_t>("batch_size"), T = config.get<int64_t>("batch_length");
  const int64_t size = config.get<std::vector<int64_t>>("size").at(0);
  const int64_t action_dim = task_action_dim(task);

  const world::Batch batch = o.synthetic ? world::synthetic_batch(B, T, action_dim, size, o.seed) : task_batch(config, B, T, o.seed);
  auto agent = make_run_agent(config, action_dim, device);
  const std::unique_ptr<dist::Group> group = o.nproc > 1 ? join_dump_group(config, place, o.nproc, *agent, device) : nullptr;
  const bool lead = !group || group->rank() == 0;
  Dumper d(lead ? o.out : "");
  d.add("batch/image", batch.image);
  d.add("batch/action", batch.action);
  d.add("batch/reward", batch.reward);
  d.add("batch/is_first", batch.is_first);
  d.add("batch/is_terminal", batch.is_terminal);
  d.add_parameters("params_before/world_model", agent->world_model());
  d.add_parameters("params_before/behavior", *agent->behavior());

  const world::ModelInput input = world::preprocess(batch, device);
  const world::TrainResult wm = dump_world_model_step(d, agent->world_model(), input);
  d.add_state("wm/start", wm.start);
  const bool replica_ok = dump_imagination(d, *agent, wm.start);
  world::Metrics metrics = agent->behavior()->train(agent->world_model(), wm.start);
  for (const auto& [k, v] : wm.metrics) metrics[k] = v;
  d.add_metrics(metrics);
  d.add_parameters("params_after/world_model", agent->world_model());
  d.add_parameters("params_after/behavior", *agent->behavior());
  bool ranks_identical = true;
  if (group) {
    const torch::Tensor sums = group->all_gather(torch::tensor({parameter_checksum(*agent)}, torch::kFloat64));
    ranks_identical = torch::equal(sums, sums[0].expand_as(sums));
  }
  const int status = replica_ok && ranks_identical ? 0 : 1;
  if (!lead) return status;

  nlohmann::json meta;
  meta["agent"] = o.agent;
  meta["presets"] = o.presets;
  meta["seed"] = o.seed;
  meta["task"] = env::canonical_task_name(task);
  meta["batch"] = o.synthetic ? "synthetic" : "task";
  meta["device"] = device.str();
  meta["imagination_replica_matches"] = replica_ok;
  meta["world_size"] = group ? group->size() : 1;
  meta["ranks_identical"] = ranks_identical;
  meta["mask_rng"] = "hrssm::Rng(seed).fork(\"mask\")";
  meta["config"] = config.to_yaml();
  d.write_index(meta);
  std::printf("%s\n", nlohmann::json({{"out", o.out}, {"losses", d.losses()},
                                      {"imagination_replica_matches", replica_ok},
                                      {"world_size", meta["world_size"]},
                                      {"ranks_identical", ranks_identical}})
                          .dump()
                          .c_str());
  return status;
}

// Read-only: the Driver is only built to run its own load_checkpoint (which checks the replay
// against the checkpoint's replay_steps); nothing is trained or written.
// A multi-rank run is read one rank at a time (`--rank`, default 0): that rank's counters and
// replay shard, without its process group.
int run_state(const std::string& logdir, int rank) {
  Config config = read_run_config(logdir, /*need_checkpoint=*/false);
  config.set("logdir", logdir);
  const int world = config.get<int>("dist.world_size");
  if (rank < 0 || rank >= world)
    throw UsageError("--rank " + std::to_string(rank) + ": the run in '" + logdir + "' has " + std::to_string(world) +
                     " rank(s), 0.." + std::to_string(world - 1));
  TrainingParts p = make_training_parts(config, /*eval_envs=*/1);
  p.options.progress = false;
  p.options.rank = rank;
  p.options.inspect_only = true;
  train::Driver driver(p.options, config, *p.agent, *p.train_envs, *p.eval_envs);
  if (!driver.load_checkpoint()) throw UsageError("--logdir '" + logdir + "' has no checkpoint.pt");
  nlohmann::json out = driver.counters_meta();  // what a checkpoint saves of the counters
  out["logdir"] = logdir;
  out["world_size"] = world;
  out["rank"] = rank;
  out["replay_steps"] = driver.replay().size();
  out["temp_files"] = find_temp_files(logdir, /*recursive=*/true);  // left by killed writers
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

CommandRegistration reg("debug", "Debugging and parity tools (subcommands dump-step, run-state)", [](CLI::App& sub) {
  sub.require_subcommand(1);
  CLI::App* dump = sub.add_subcommand(
      "dump-step", "Run one gradient step on one batch and write inputs, mask, random draws, parameters before/"
                   "after, intermediates and losses as .npy files with an index.json");
  auto o = std::make_shared<DumpOptions>();
  dump->add_option("--agent", o->agent, "Agent: dreamerv3 or an HRSSM variant (hrssm, hrssm-nomask, ...)")
      ->capture_default_str();
  dump->add_option("--preset", o->presets, "Config presets (paper, small, debug, maniskill, maniskill_small); repeatable")->take_all();
  dump->add_option("--task", o->task, "Task (default: the config's)");
  dump->add_option("--seed", o->seed, "Run seed")->capture_default_str();
  dump->add_option("--out", o->out, "Output folder")->required();
  dump->add_flag("--synthetic", o->synthetic, "Random images/actions/rewards instead of a batch from the task");
  dump->add_option("--nproc", o->nproc,
                   "Run the step data-parallel on N ranks (Gloo on 127.0.0.1), each with this seed and batch; rank 0 "
                   "writes the dump, index.json's ranks_identical says whether all ranks ended equal")
      ->capture_default_str();
  dump->add_option("--set", o->sets, "Config override key=value (repeatable)");
  o->flags.add(*dump, "--device", "device", "cpu (default for this command), cuda or cuda:N");
  o->flags.add(*dump, "--threads", "threads", "LibTorch intra-op threads (0 = the number of hardware cores)");
  CLI::App* state = sub.add_subcommand(
      "run-state", "Load a run's checkpoint and the replay it names, as a resume would, and print the counters "
                   "(frames, gradient steps, replay steps, leftover temporary files) as JSON");
  auto logdir = std::make_shared<std::string>();
  auto rank = std::make_shared<int>(0);
  state->add_option("--logdir", *logdir, "Run directory")->required();
  state->add_option("--rank", *rank, "Of a multi-rank run: whose counters and replay shard to read")->capture_default_str();
  return std::function<int()>([o, dump, logdir, rank] { return dump->parsed() ? run(*o) : run_state(*logdir, *rank); });
});

}  // namespace
}  // namespace hrssm::cli
