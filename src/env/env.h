// Env: a dm_env-style pixel environment on a Task (reset/step returning a TimeStep).
//
// One Env owns its compiled mjModel (tasks edit per-episode model fields), its mjData and its
// renderer state. Actions are clipped to [-1, 1]; one agent step runs `action_repeat` control
// steps with the same action and sums their rewards; the image is rendered after the last.
// After a LAST step the next step() resets (dm_env semantics).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/rng.h"
#include "env/physics.h"
#include "env/task.h"
#include "env/visual_hook.h"
#include "render/renderer.h"

namespace hrssm::env {

struct EnvConfig {
  int width = 64;
  int height = 64;
  int action_repeat = 2;
  int camera = -1;                // -1 = the task's own (TaskTraits::default_camera)
  bool render = true;             // false: physics only (image stays empty)
  bool segmentation = false;      // also fill TimeStep::segmentation
  int time_limit_steps = 0;       // control steps per episode; 0 = the task's (1000)
  bool reference_quality = false; // 640x480 buffer + 4x MSAA, as dm_control
  bool shadows = true;
  VisualStyle style = VisualStyle::standard();
};

struct TimeStep {
  std::vector<uint8_t> image;          // height*width*3, row 0 = top
  std::vector<int32_t> segmentation;   // height*width geom ids (-1 = skybox), when requested
  std::vector<double> obs;             // the task's state observation
  double reward = 0.0;                 // summed over the action repeat; 0 on the reset step
  double discount = 1.0;
  bool is_first = false;
  bool is_last = false;
  bool is_terminal = false;
  int agent_step = 0;                  // agent steps since reset
  int8_t success = -1;                 // -1: the task has no success metric; else 0/1 now
};

class Env {
 public:
  Env(std::unique_ptr<Task> task, const EnvConfig& cfg, uint64_t seed);
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  // Starts the next episode from the env's own random stream.
  const TimeStep& reset();
  // Reseeds every random stream of the env from `seed`, then resets.
  const TimeStep& reset(uint64_t seed);
  // `action` has action_dim() floats; values are clipped to [-1, 1].
  const TimeStep& step(const float* action);
  const TimeStep& step(const std::vector<float>& action) { return step(action.data()); }

  int action_dim() const;
  int obs_dim() const { return obs_dim_; }
  const TimeStep& last() const { return ts_; }
  const Task& task() const { return *task_; }
  const TaskTraits& traits() const { return traits_; }
  // The task's controller (Task::controller): action size, controls, substeps, scripted policy.
  const Controller& controller() const { return *controller_; }
  const EnvConfig& config() const { return cfg_; }
  Physics& physics() { return phys_; }
  const Physics& physics() const { return phys_; }
  int n_sub_steps() const { return n_sub_steps_; }
  // What the last reset drew beyond qpos/qvel (Task::reset_info).
  nlohmann::json reset_info() const { return task_->reset_info(phys_); }

  // Installs a distraction (takes ownership; null removes it). Takes effect at the next reset.
  void set_hook(std::unique_ptr<VisualHook> hook);
  VisualHook* hook() { return hook_.get(); }
  // Models this env has built (compiled or copied from the process cache), the first included.
  // A style change at reset restyles in place when it can (env/restyle.h) and then builds none.
  int model_builds() const { return model_builds_; }
  // Renders the current state into ts_.image (and segmentation) without stepping.
  void render_now();

 private:
  void compile(const VisualStyle& style);
  // Switches to another style: in place when the model allows it (env/restyle.h), else by
  // recompiling.
  void restyle(const VisualStyle& style);
  void observe_and_render();

  std::unique_ptr<Task> task_;
  TaskTraits traits_;
  Controller* controller_;  // the task's, or its shared DmcController
  EnvConfig cfg_;
  Physics phys_;
  VisualStyle style_;
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::unique_ptr<VisualHook> hook_;
  Rng rng_;
  TimeStep ts_;
  std::vector<float> action_;  // the clipped action of the current step
  int n_sub_steps_ = 1;
  int time_limit_ = 1000;
  int control_count_ = 0;
  int obs_dim_ = 0;
  int model_builds_ = 0;
  bool need_reset_ = true;
};

// Compiles an MJCF document held in memory (through MuJoCo's virtual file system).
// Throws std::runtime_error with MuJoCo's message on failure. The caller owns the model.
mjModel* compile_mjcf(const std::string& xml);

}  // namespace hrssm::env
