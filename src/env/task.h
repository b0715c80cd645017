// Task: what makes one benchmark task (EnvPool style: a small class per task on a shared base).
//
// A task supplies its MJCF (written by us from docs/tasks.md), resolves the ids it needs once per
// compiled model, randomises the episode start, and computes reward and state observations (the
// dm_control core, virtual); its traits are one plain struct and its controller a small interface
// of its own. Everything else (compiling, stepping order, action repeat, time limit, rendering)
// is the Env's.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/rng.h"
#include "env/physics.h"
#include "env/visual_style.h"

namespace hrssm::env {

// What the Distracting Control Suite port (modes distracting_cs and camera, docs/tasks.md §5c)
// needs of a task it supports.
struct DcsTraits {
  double floor_alpha = 0.3;           // alpha of material "grid" at every reset
  bool camera_upper_quadrant = true;  // the camera walk stays in the upper quadrant
};

// What a task is beyond its dynamics: plain values the Env, the env options and the distractions
// read (TaskTraits{} is a DMC task's).
struct TaskTraits {
  // Episode length in control steps.
  int time_limit_steps = 1000;
  // The action repeat a run of this task gets when no preset, override or flag sets
  // env.action_repeat (envapi::apply_task_env_defaults): 0 = the config's default (2, the
  // reference's DMC setting); 1 for the manipulation tasks (maniskill-tasks.md §1).
  int default_action_repeat = 0;
  // The camera the agent's pixels come from when env.camera is -1 (docs/spec.md §9).
  int default_camera = 0;
  // Natural-video mode uses the grey-floor materials for this domain (walker, cheetah, hopper).
  bool white_floor_domain = false;
  // The DCS traits of this domain; none for a domain the DCS port does not support.
  std::optional<DcsTraits> dcs;
  // The distraction mode a run of this task gets when its config leaves distraction.mode at
  // "none" but names a source (distract::distractions_from_config): "none" for DMC, "images" for
  // the manipulation tasks (their reference draws a real scene per episode).
  std::string default_distraction = "none";
  // Whether the task defines a success metric (an info value only; it never ends an episode).
  bool has_success = false;
  // Factor applied to rewards inside the bisimulation loss only (hrssm-spec.md §5.3): 1 for the
  // DMC tasks; the manipulation tasks map their per-step range onto [0, 2]. The run setup passes
  // it to the world model (envapi::resolve_bisim_reward_scale).
  double bisim_reward_scale = 1.0;
};

// A DMC task's traits: the defaults, the domain's DCS traits (none where the port has no
// support) and whether natural video greys its floor.
TaskTraits dmc_traits(std::optional<DcsTraits> dcs, bool white_floor_domain = false);

// How the agent's action drives the physics once per control step. DmcController is the dm_control
// way; the manipulation tasks bring their own (pd_ee_delta_pose, env/manip/manip_task.h).
class Controller {
 public:
  virtual ~Controller() = default;
  // The agent's action size.
  virtual int action_dim(const mjModel* m) const = 0;
  // Once per control step, before advance(): turns the clipped action (action_dim values in
  // [-1, 1]) into controls.
  virtual void apply_action(Physics& p, const float* action) = 0;
  // Advances one control step of n physics substeps.
  virtual void advance(Physics& p, int n_sub_steps) = 0;
  // A hand-written demonstration policy, when the task has one (the manipulation tasks'
  // reach-close-lift and push; `hrssm rollout --policy scripted`, the baselines): writes the
  // action for the current state, `step` control steps after the reset. false: none.
  virtual bool scripted_action(const Physics& p, int step, float* action) const { return false; }
};

// One control per actuator: d->ctrl = action, then Physics::control_step; no scripted policy.
class DmcController : public Controller {
 public:
  int action_dim(const mjModel* m) const override { return m->nu; }
  void apply_action(Physics& p, const float* action) override {
    for (int i = 0; i < p.m->nu; ++i) p.d->ctrl[i] = action[i];
  }
  void advance(Physics& p, int n_sub_steps) override { p.control_step(n_sub_steps); }
};

class Task {
 public:
  virtual ~Task() = default;

  // Canonical name, e.g. "walker_walk"; domain, e.g. "walker".
  virtual std::string name() const = 0;
  virtual std::string domain() const = 0;
  // The full MJCF document in the given style (use common_assets_xml(style)).
  virtual std::string mjcf(const VisualStyle& style) const = 0;
  // Control timestep in seconds; n_sub_steps = round(control_timestep / model timestep).
  virtual double control_timestep() const = 0;
  // Episode length, default repeat, camera, distraction, success metric, bisimulation factor.
  virtual TaskTraits traits() const { return {}; }
  // The controller the Env drives this task with: a shared DmcController unless the task has
  // its own (which then lives as long as the task).
  virtual Controller& controller();

  // Resolve element ids by name; called after every (re)compilation of the model.
  virtual void bind(const mjModel* m) = 0;
  // dm_control initialize_episode: write qpos/qvel (and model fields), may step physics.
  // Called after mj_resetData + forward; the Env runs the final forward without actuation.
  virtual void initialize_episode(Physics& p, Rng& rng) = 0;
  // Reward of the current state; d->ctrl holds the action applied in the last control step.
  virtual double reward(const Physics& p) const = 0;
  // State observation vector in dm_control's key order, flattened.
  virtual void observe(const Physics& p, std::vector<double>& out) const = 0;
  // What the reset drew that is not in qpos/qvel (e.g. reacher's target position).
  virtual nlohmann::json reset_info(const Physics& p) const { return nlohmann::json::object(); }
  // Termination (discount 0); no task here terminates.
  virtual bool terminated(const Physics& p) const { return false; }
  // Success of the current state (meaningful only when traits().has_success).
  virtual bool success(const Physics& p) const { return false; }
};

using TaskFactory = std::unique_ptr<Task> (*)();

// The registry of tasks. Names: canonical ("walker_walk") plus the reference's spellings
// ("dmc_walker_walk", domain "cup" for ball_in_cup, "cup_catch").
std::vector<std::string> task_names();
// Throws UsageError("unknown task 'x'; known tasks: ...") for an unknown name.
std::unique_ptr<Task> make_task(const std::string& name);
// Canonical name for any accepted spelling; throws UsageError when unknown.
std::string canonical_task_name(const std::string& name);

// Used by each task file: static TaskRegistration reg("walker_walk", [] { ... });
struct TaskRegistration {
  TaskRegistration(const char* name, TaskFactory factory);
};

}  // namespace hrssm::env
