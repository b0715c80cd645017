#include "train/driver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "common/error.h"
#include "common/run_dir.h"
#include "nn/dist.h"
#include "train/collector.h"
#include "train/evaluate.h"
#include "train/pool_views.h"
#include "train/run_media.h"
#include "train/saliency.h"
#include "world/video_pred.h"

namespace hrssm::train {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void handle_stop_signal(int) { g_stop.store(true); }

// A frame count of `block`: any number >= 0 ("1e6", 2500), cut to whole frames.
void frames_field(fields::Visitor& v, const std::string& block, const std::string& key, int64_t& frames) {
  double value = static_cast<double>(frames);
  v.field(key, value);
  if (!(value >= 0)) throw UsageError("config " + block + "." + key + " must be >= 0, got " + std::to_string(value));
  frames = static_cast<int64_t>(value);
}

// The seed is an int64 config key.
void seed_field(fields::Visitor& v, uint64_t& seed) {
  int64_t value = static_cast<int64_t>(seed);
  v.field("seed", value);
  seed = static_cast<uint64_t>(value);
}

// Moves the next due frame count of a schedule of period `every` > 0 (evaluations, checkpoints,
// videos) on by whole periods until it is past `frames`.
void advance_past(int64_t& next, int64_t frames, int64_t every) {
  while (next <= frames) next += every;
}

// A rank's folder under <logdir>/replay (several ranks only).
std::filesystem::path rank_dir(const DriverOptions& o) {
  return std::filesystem::path(o.logdir) / "replay" / ("rank-" + std::to_string(o.rank));
}

replay::ReplayOptions replay_options(const DriverOptions& o, const env::EnvPool& envs, const env::Env& e) {
  replay::ReplayOptions r = o.replay;
  r.height = e.config().height;
  r.width = e.config().width;
  r.channels = 3;
  r.action_dim = envs.action_dim();
  r.num_envs = envs.size();
  if (r.on_disk)
    r.spill_dir = (o.world_size > 1 ? rank_dir(o) / "spill" : std::filesystem::path(o.logdir) / "replay_spill").string();
  return r;
}

}  // namespace

uint64_t rank_seed(uint64_t seed, int rank) {
  // Kept in int64's range: the seed is a config value.
  return rank == 0 ? seed : Rng(seed).fork("rank", static_cast<uint64_t>(rank)).next_u64() >> 1;
}

void visit(fields::Visitor& v, DriverOptions& o) {
  v.block("");
  HRSSM_FIELD(v, o, logdir);
  seed_field(v, o.seed);
  v.field("env.action_repeat", o.action_repeat);  // env's other keys are the env's
  HRSSM_FIELD(v, o, batch_size);
  HRSSM_FIELD(v, o, batch_length);
  v.block("run");
  frames_field(v, "run", "steps", o.steps);
  frames_field(v, "run", "prefill", o.prefill);
  HRSSM_FIELD(v, o, pretrain);
  HRSSM_FIELD(v, o, train_ratio);
  frames_field(v, "run", "eval_every", o.eval_every);
  HRSSM_FIELD(v, o, eval_episodes);
  frames_field(v, "run", "log_every", o.log_every);
  frames_field(v, "run", "checkpoint_every", o.checkpoint_every);
  HRSSM_FIELD(v, o, keep_checkpoints);
  HRSSM_FIELD(v, o, tensorboard);
  HRSSM_FIELD(v, o, tensorboard_media);
  frames_field(v, "run", "video_pred_every", o.video_pred_every);
  HRSSM_FIELD(v, o, max_nonfinite_steps);
  HRSSM_FIELD(v, o, envs);
  visit(v, o.replay);
  v.block("dist");
  HRSSM_FIELD(v, o, world_size);
  HRSSM_FIELD(v, o, backend);
  HRSSM_FIELD(v, o, bucket_mb);
  v.field("timeout", o.timeout_seconds);
  v.field("connect_timeout", o.connect_timeout_seconds);
}

DriverOptions::DriverOptions() { fields::load_defaults(*this); }

DriverOptions DriverOptions::from_config(const Config& c) {
  if (c.get<std::string>("logdir").empty()) throw UsageError("config logdir is empty");
  DriverOptions o = fields::read<DriverOptions>(c);
  KeptBudgets{o.keep_checkpoints};  // UsageError for a budget that is not a whole number of frames
  if (o.world_size < 1) throw UsageError("config dist.world_size must be >= 1, got " + std::to_string(o.world_size));
  if (o.backend != "auto" && o.backend != "gloo" && o.backend != "nccl")
    throw UsageError("config dist.backend must be auto, gloo or nccl, got '" + o.backend + "'");
  if (o.bucket_mb < 1) throw UsageError("config dist.bucket_mb must be >= 1");
  if (!(o.timeout_seconds > 0) || !(o.connect_timeout_seconds > 0))
    throw UsageError("config dist.timeout and dist.connect_timeout must be > 0 seconds");
  if (o.envs < 1) throw UsageError("config run.envs must be >= 1");
  if (o.action_repeat < 1) throw UsageError("config env.action_repeat must be >= 1");
  if (o.batch_size < 1 || o.batch_length < 2) throw UsageError("config batch_size >= 1 and batch_length >= 2 needed");
  if (o.train_ratio <= 0) throw UsageError("config run.train_ratio must be > 0");
  if (o.eval_episodes < 1) throw UsageError("config run.eval_episodes must be >= 1");
  if (o.replay.capacity < 1)
    throw UsageError("config replay.size must be >= 1, got " + std::to_string(o.replay.capacity));
  if (o.replay.chunk_steps < 1) throw UsageError("config replay.chunk must be >= 1");
  if (o.max_nonfinite_steps < 1) throw UsageError("config run.max_nonfinite_steps must be >= 1");
  if (o.batch_size % o.world_size != 0)
    throw UsageError("config batch_size " + std::to_string(o.batch_size) + " is the global batch and must divide by " +
                     "dist.world_size " + std::to_string(o.world_size) + " (each rank samples batch_size / world_size)");
  return o;
}

Driver::Driver(const DriverOptions& options, const Config& config, agent::Agent& agent, env::EnvPool& train_envs,
               env::EnvPool& eval_envs, dist::Group* group)
    : options_(options),
      config_(config),
      agent_(agent),
      train_envs_(train_envs),
      eval_envs_(eval_envs),
      rng_(Rng(options.seed).fork("driver")),
      should_train_(options.train_every()),
      // Logging runs on policy steps, as the reference (log_every frames / action_repeat).
      // ... of this rank, so log_every counts the frames of all ranks.
      should_log_(static_cast<double>(options.log_every) /
                  static_cast<double>(options.action_repeat * options.world_size)),
      kept_budgets_(options.keep_checkpoints),
      collective_(make_collective(group, agent.device())) {
  if (options_.logdir.empty()) throw UsageError("driver: empty logdir");
  if (!options_.inspect_only &&
      (collective_->size() != options_.world_size || collective_->rank() != options_.rank))
    throw std::logic_error("driver: the process group does not match dist.world_size / the rank");
  std::filesystem::create_directories(options_.logdir);
  // A fixed replay seed still gives each rank its own sampling stream.
  const int64_t replay_seed = options_.replay.seed >= 0 ? options_.replay.seed + options_.rank : options_.replay.seed;
  replay_ = std::make_unique<replay::Replay>(replay_options(options_, train_envs_, train_envs_.env(0)),
                                             replay::replay_rng(options_.seed, replay_seed));
  collector_ = std::make_unique<Collector>(train_envs_, *replay_, [this](const EpisodeEnd& e) {
    finished_returns_.push_back(e.episode_return);
    finished_lengths_.push_back(e.length);
    ++counters_.train_episodes;
  });
  collective_->sync_gradients(agent_, options_.bucket_bytes());
}

Driver::~Driver() = default;

void Driver::request_stop() { g_stop.store(true); }

void Driver::install_signal_handlers() {
  std::signal(SIGINT, handle_stop_signal);
  std::signal(SIGTERM, handle_stop_signal);
}

bool Driver::stop_requested() const { return g_stop.load(); }

bool Driver::stop_agreed() {
  const std::vector<double> flags = collective_->sum({stop_requested() ? 1.0 : 0.0, diverged_why_.empty() ? 0.0 : 1.0});
  if (flags[1] > 0.0)
    throw TrainingDiverged(diverged_why_.empty() ? "another rank's policy step saw NaN or Inf probabilities or actions "
                                                   "(non-finite logits: the network's weights are no longer finite)"
                                                 : diverged_why_);
  return stopped_ = flags[0] > 0.0;
}

void Driver::start_episodes() {
  // Fresh episodes with seeds from the run seed and the resume count, so a resumed run does not
  // replay the episodes it already saw.
  std::vector<uint64_t> seeds(static_cast<size_t>(train_envs_.size()));
  for (int i = 0; i < train_envs_.size(); ++i)
    seeds[i] = Rng(options_.seed).fork("train_env_reset", counters_.resumes * 1000 + i).next_u64();
  collector_->start_episodes(seeds);
  policy_state_ = agent::PolicyState{};
}

void Driver::step_envs() {
  const auto timed = timers_.scope(Section::kEnv);
  collector_->step();
  counters_.policy_steps += train_envs_.size();
}

void Driver::prefill() {
  // Uniform random actions in [-1, 1] until `prefill` policy steps (summed over envs; counted
  // again from a resume whose replay was reset).
  while (counters_.policy_steps < prefill_until_ && !stop_agreed()) {
    for (auto& a : collector_->actions()) a = static_cast<float>(rng_.uniform(-1.0, 1.0));
    step_envs();
  }
  policy_state_ = agent::PolicyState{};
}

void Driver::train_if_due() {
  int64_t steps = 0;  // the same on every rank: the ranks' counters move in lockstep
  if (!counters_.pretrained) {
    steps = options_.pretrain;
    counters_.pretrained = true;
  } else {
    steps = should_train_(counters_.policy_steps);
  }
  const torch::Device device = agent_.device();
  const auto timed = timers_.scope(Section::kTrain);
  for (int64_t k = 0; k < steps; ++k) {
    // Wall-clock seconds of one gradient step, batch sampling included (the paper's running-time
    // comparison). On CUDA a step can return before its kernels finish; once the launch queue is
    // full the mean over a log interval still tracks the device's rate, and `fps` is the
    // end-to-end figure.
    const auto start = std::chrono::steady_clock::now();
    world::Batch batch = replay_->sample(options_.rank_batch(), options_.batch_length, device);
    last_good_.before_step(checkpoint_parts(agent_),
                           {counters_.gradient_steps, agent_.behavior_updates(), frames()});
    const world::Metrics metrics = agent_.train(batch);
    ++counters_.gradient_steps;
    const std::vector<std::string>& skipped = agent_.nonfinite();
    // A skipped world-model step skips the whole step (agent.h): the model is as it was.
    last_good_.after_step(
        std::none_of(skipped.begin(), skipped.end(), [](const std::string& s) { return s.rfind("model:", 0) == 0; }));
    if (!skipped.empty()) {
      count_nonfinite_step(skipped);  // its metrics are NaN: not logged
      continue;
    }
    consecutive_nonfinite_ = 0;
    if (options_.video_pred_every > 0 && frames() >= next_video_frames_) {
      write_model_videos(batch);
      advance_past(next_video_frames_, frames(), options_.video_pred_every);
    }
    logger_->scalars(metrics);
    logger_->scalar("train_step_seconds",
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
}

void Driver::count_nonfinite_step(const std::vector<std::string>& what) {
  ++counters_.nonfinite_steps;
  ++consecutive_nonfinite_;
  std::string names;
  for (const auto& w : what) names += (names.empty() ? "" : ", ") + w;
  logger_->scalar("nonfinite_steps", static_cast<double>(counters_.nonfinite_steps));
  if (consecutive_nonfinite_ == 1)
    std::fprintf(stderr, "hrssm train: warning: gradient step %lld skipped, NaN or Inf in: %s\n",
                 static_cast<long long>(counters_.gradient_steps), names.c_str());
  if (consecutive_nonfinite_ >= options_.max_nonfinite_steps)
    throw TrainingDiverged(std::to_string(consecutive_nonfinite_) + " gradient steps in a row had a NaN or Inf loss " +
                           "or gradient (the last in: " + names + ")");
}

std::string Driver::restore_last_good() {
  const LastGoodState::Saved* good = last_good_.last_good();
  if (!good)
    return "No gradient step had changed the model; its state at " + std::to_string(frames()) + " frames is saved in " +
           checkpoint_path() + ".";
  good->state.restore(checkpoint_parts(agent_));
  const SnapshotCounters& c = good->counters;
  counters_.gradient_steps = c.gradient_steps;
  agent_.set_behavior_updates(c.behavior_updates);
  return "The state from before gradient step " + std::to_string(c.gradient_steps + 1) + " is saved in " +
         checkpoint_path() + ": the weights and optimisers of " +
         "gradient step " + std::to_string(c.gradient_steps) + " (as they were at " + std::to_string(c.frames) +
         " frames), with the replay and counters of " + std::to_string(frames()) + " frames.";
}

int Driver::stop_diverged(const std::string& why, bool may_save) {
  const int64_t diverged_at = counters_.gradient_steps;
  std::string state;
  if (may_save) {
    state = restore_last_good();
    save_checkpoint();
  } else if (counters_.checkpoints > 0 || resumed_) {
    state = "Nothing was saved: " + checkpoint_path() + " still holds the last good state.";
  } else {
    state = "No checkpoint was written before it diverged.";
  }
  std::fprintf(stderr,
               "hrssm train: training diverged at %lld frames, gradient step %lld: %s.\n%s\nLower the learning rates "
               "(model.lr, actor.lr, critic.lr) or raise the gradient clipping, then resume (the same command with "
               "the new --set values and --override-config) or start again.\n",
               static_cast<long long>(frames()), static_cast<long long>(diverged_at), why.c_str(), state.c_str());
  logger_->write(frames());
  return kDivergedExitCode;
}

void Driver::collect_step() {
  train_if_due();
  log_if_due(false);
  std::vector<float>& actions = collector_->actions();
  {
    const auto timed = timers_.scope(Section::kAct);
    const torch::Tensor action = agent_.policy(image_view(train_envs_), first_view(train_envs_), policy_state_,
                                               /*training=*/true)
                                     .to(torch::kCPU, torch::kFloat32)
                                     .contiguous();
    try {
      nn::throw_if_nonfinite_sampled();  // the deferred checks of this step's draws (after the sync above)
    } catch (const nn::NonFiniteLogits& e) {
      diverged_why_ = e.what();  // every rank stops at the next stop_agreed(); these draws were uniform
    }
    std::copy(action.data_ptr<float>(), action.data_ptr<float>() + actions.size(), actions.begin());
  }
  if (diverged_why_.empty() && !std::all_of(actions.begin(), actions.end(), [](float a) { return std::isfinite(a); }))
    diverged_why_ = "the policy's actions are NaN or Inf (the actor's weights are no longer finite)";
  // A diverged policy's actions reach neither the envs nor the replay (which a resume trains on):
  // zeros instead, on this rank; the ranks stop together at the next stop_agreed().
  if (!diverged_why_.empty()) std::fill(actions.begin(), actions.end(), 0.f);
  step_envs();
}

void Driver::log_if_due(bool force) {
  if (should_log_(counters_.policy_steps) == 0 && !force) return;
  double r = 0.0, l = 0.0;
  for (size_t i = 0; i < finished_returns_.size(); ++i) {
    r += finished_returns_[i];
    l += static_cast<double>(finished_lengths_[i]);
  }
  // Episodes, returns and the replay are summed over the ranks; the losses averaged below.
  const std::vector<double> sums =
      collective_->sum({r, l, static_cast<double>(finished_returns_.size()), static_cast<double>(counters_.train_episodes),
                      static_cast<double>(replay_->size())});
  if (sums[2] > 0) {
    logger_->scalar("train_return", sums[0] / sums[2]);
    logger_->scalar("train_length", sums[1] / sums[2]);
  }
  finished_returns_.clear();
  finished_lengths_.clear();
  logger_->scalar("train_episodes", sums[3]);
  logger_->scalar("dataset_size", sums[4]);
  logger_->scalar("gradient_steps", static_cast<double>(counters_.gradient_steps));
  logger_->scalar("policy_steps", static_cast<double>(counters_.policy_steps * options_.world_size));
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - last_log_time_).count();
  if (seconds > 0.0 && frames() > last_log_frames_)
    logger_->scalar("fps", static_cast<double>(frames() - last_log_frames_) / seconds);
  last_log_time_ = now;
  last_log_frames_ = frames();
  log_machine_stats();
  collective_->average_logged(*logger_);
  logger_->write(frames());
  if (!options_.progress) return;
  std::map<std::string, double> shown;
  for (const char* key : {"train_return", "model_loss", "actor_loss", "value_loss"}) {
    auto it = logger_->last().find(key);
    if (it != logger_->last().end()) shown[key] = it->second;
  }
  std::fprintf(stderr, "%s\n", progress_->line(frames(), shown).c_str());
}

void Driver::evaluate_now() {
  // Rank 0 evaluates; the others wait for it at their next collective (dist.timeout).
  collective_->average_logged(*logger_);
  if (options_.rank != 0) {
    ++counters_.evaluations;
    logger_->write(frames());  // an in-memory logger: drops what rank 0 has written
    return;
  }
  EvalOptions eo;
  eo.episodes = options_.eval_episodes;
  // One episode of env 0 as a GIF (what the agent sees, distraction included), its cost logged.
  TfEventWriter* media = options_.tensorboard_media ? logger_->tensorboard() : nullptr;
  const auto& view = eval_envs_.env(0).config();
  EpisodeFrames episode(view.width, view.height);
  if (media) {
    eo.first_episode_frame = [&episode](const uint8_t* rgb) { episode.add(rgb); };
    eo.first_episode_action = [&episode, dim = agent_.action_dim()](const float* a) { episode.add_action(a, dim); };
  }
  const EvalResult r = [&] {
    const auto timed = timers_.scope(Section::kEval);
    return evaluate(agent_, eval_envs_, eo);
  }();
  if (media) {
    const auto start = std::chrono::steady_clock::now();
    media->write_image(frames(), episode_gif(episode, eo.video_fps));
    const auto maps_start = std::chrono::steady_clock::now();
    // Grad-CAM of the reward head over that episode, replayed (train/saliency.h): no RNG draw kept.
    const torch::Tensor maps = saliency_snapshot(agent_, episode, SaliencyTarget::kReward);
    if (maps.size(0) > 0) media->write_image(frames(), video_gif(maps, kSaliencySnapshotFps, kEvalSaliencyTag));
    media->flush();
    const auto end = std::chrono::steady_clock::now();
    logger_->scalar("time/eval_media_seconds", std::chrono::duration<double>(end - start).count());
    logger_->scalar("time/eval_saliency_seconds", std::chrono::duration<double>(end - maps_start).count());
  }
  ++counters_.evaluations;
  logger_->scalar("eval_return", r.mean());
  logger_->scalar("eval_return_std", r.stddev());
  if (!r.success.empty()) {  // tasks with a success metric (the manipulation tasks)
    logger_->scalar("eval_success_rate", r.success_rate());
    logger_->scalar("eval_success_once_rate", r.success_once_rate());
  }
  double l = 0.0;
  for (auto x : r.lengths) l += static_cast<double>(x);
  logger_->scalar("eval_length", l / static_cast<double>(r.lengths.size()));
  logger_->scalar("eval_episodes", static_cast<double>(r.returns.size()));
  // Every row names its counters (an eval row can also carry training scalars logged since the
  // last log row).
  logger_->scalar("gradient_steps", static_cast<double>(counters_.gradient_steps));
  logger_->scalar("policy_steps", static_cast<double>(counters_.policy_steps * options_.world_size));
  log_machine_stats();
  logger_->write(frames());
}

void Driver::write_model_videos(const world::Batch& batch) {
  TfEventWriter* media = options_.tensorboard_media ? logger_->tensorboard() : nullptr;
  world::WorldModel& model = agent_.world_model();
  if (!media || (!model.decoder && !model.mask_generator())) return;
  const auto start = std::chrono::steady_clock::now();
  const double fps = EvalOptions{}.video_fps;
  if (model.decoder) media->write_image(frames(), video_gif(world::open_loop_video(model, batch), fps, kVideoPredTag));
  if (model.mask_generator())
    media->write_image(frames(), video_gif(world::masked_input_video(model, batch), fps, kMaskedInputsTag));
  media->flush();
  logger_->scalar("time/video_pred_seconds",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void Driver::log_machine_stats() {
  for (const auto& [name, value] : machine_->sample(replay_->memory_bytes())) logger_->scalar(name, value);
  for (const auto& [name, value] : timers_.take()) logger_->scalar(name, value);
}

int Driver::run() {
  g_stop.store(false);
  // Several ranks: a rank that saw NaN probabilities goes on with uniform draws until the ranks
  // agree to stop (stop_agreed), instead of throwing inside a step the others wait in.
  nn::defer_cpu_sampling_checks(collective_->size() > 1);
  // run.prefill counts the policy steps of all ranks.
  prefill_until_ = (options_.prefill + options_.world_size - 1) / options_.world_size;
  resumed_ = load_checkpoint();
  // Every rank starts from rank 0's weights (identical after a resume too: all load the same
  // checkpoint); a replay reset on any rank makes every rank prefill again (lockstep).
  collective_->broadcast_parameters(agent_);
  prefill_until_ = collective_->max(prefill_until_);
  if (resumed_) ++counters_.resumes;
  if (resumed_ && options_.progress)  // scripts/chaos.sh checks that a resume continues these counters
    std::fprintf(stderr, "hrssm train: resuming at %lld frames, %lld gradient steps, %lld replay steps\n",
                 static_cast<long long>(frames()), static_cast<long long>(counters_.gradient_steps),
                 static_cast<long long>(replay_->size()));
  for (int64_t budget : missed_on_resume_)
    if (options_.rank == 0)
      std::fprintf(stderr,
                   "hrssm train: warning: run.keep_checkpoints has %lld frames, which this run passed before it was "
                   "resumed at %lld frames without keeping it: %s is not written\n",
                   static_cast<long long>(budget), static_cast<long long>(frames()),
                   kept_checkpoint_path(options_.logdir, budget).c_str());
  // Rank 0 writes the run's files; the other ranks log in memory (their means are averaged in).
  if (options_.rank == 0) config_.save_yaml((std::filesystem::path(options_.logdir) / kRunConfigFile).string());
  logger_ = std::make_unique<Logger>(options_.rank == 0 ? options_.logdir : std::string(), options_.tensorboard);
  progress_ = std::make_unique<ProgressLine>(options_.steps, frames());
  machine_ = std::make_unique<MachineStats>(agent_.device());
  timers_ = SectionTimers();
  if (options_.tensorboard_media && logger_->tensorboard()) write_run_start_media(*logger_->tensorboard(), config_);
  last_log_time_ = std::chrono::steady_clock::now();
  last_log_frames_ = frames();
  next_video_frames_ = 0;
  if (options_.video_pred_every > 0) advance_past(next_video_frames_, frames(), options_.video_pred_every);
  if (!resumed_) {
    next_eval_frames_ = 0;
    next_checkpoint_frames_ = options_.checkpoint_every;
  }
  start_episodes();
  prefill();
  try {
    train_loop();
  } catch (const TrainingDiverged& e) {
    return stop_diverged(e.what(), /*may_save=*/true);
  } catch (const nn::NonFiniteLogits& e) {
    // A categorical draw from probabilities that non-finite weights made NaN, seen before the
    // draw (nn/dist.h): divergence, not a bug. Thrown at once by one process's CPU draws; the
    // ranks' draws are checked deferred (run() below), so one rank alone never gets here, where
    // the save's barriers would wait for the others.
    return stop_diverged(e.what(), /*may_save=*/collective_->size() == 1);
  }
  log_if_due(/*force=*/true);
  save_checkpoint();
  // One process also counts a request that came after the last agreement; ranks keep the agreed one.
  return (collective_->size() > 1 ? stopped_ : stop_requested()) ? 130 : 0;
}

void Driver::train_loop() {
  bool stop = stop_agreed();
  while (!stop) {
    if (options_.eval_episodes > 0 && options_.eval_every > 0 && frames() >= next_eval_frames_) {
      evaluate_now();
      advance_past(next_eval_frames_, frames(), options_.eval_every);
    }
    if (frames() >= options_.steps) break;
    collect_step();
    stop = stop_agreed();  // before the saves below, which must not keep a diverged step's weights
    keep_due_checkpoints();
    if (options_.checkpoint_every > 0 && frames() >= next_checkpoint_frames_) {
      // Advanced first, so the checkpoint records the next one (a resume would otherwise save
      // again right after its first step).
      advance_past(next_checkpoint_frames_, frames(), options_.checkpoint_every);
      const auto timed = timers_.scope(Section::kCheckpoint);
      save_checkpoint();
    }
  }
}

}  // namespace hrssm::train
