// The public environment API of hrssm (target hrssm::env, no LibTorch): the pixel tasks of
// `hrssm tasks`, a pool of N of them stepped on worker threads into buffers the caller reads,
// and the distractions of `hrssm train --distraction`.
//
//   hrssm::EnvOptions o;                 // 64x64 frames, the task's camera and action repeat
//   o.distraction = "video";             // optional: any mode `hrssm train --help` lists
//   hrssm::EnvPool envs("cartpole_swingup", o, /*num_envs=*/4, /*seed=*/0);
//   envs.reset();
//   std::vector<float> actions(envs.size() * envs.action_spec().dim, 0.f);
//   while (!envs.is_last()[0]) {
//     envs.step(actions.data());         // then read envs.images(), rewards(), ...
//   }
//
// Frames are uint8 RGB, row-major (height, width, 3), row 0 = top; env i's frame is bytes
// [i * H*W*3, (i+1) * H*W*3) of images(). Actions are clipped to [-1, 1]. One step repeats the
// action `action_repeat` times and sums the rewards. A step after a LAST step resets that env
// (dm_env semantics), so a pool can be stepped forever.
//
// Seeding: env i draws from the stream "eval_env" i of the seed (its distraction from
// "eval_distraction" i), the streams `hrssm eval` uses for a run of that seed: a pool built
// with a run's seed and env settings (Policy::env_options()) plays the episodes `hrssm eval`
// plays. Errors (unknown task, bad option) are std::runtime_error with a message for the user.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hrssm/version.h"

namespace hrssm {

struct EnvOptions {
  int height = 64;
  int width = 64;
  int camera = -1;         // MuJoCo camera id; -1 = the task's own camera
  int action_repeat = 0;   // control steps per agent step; 0 = the task's own (2; 1 for lift_cube, turn_faucet)
  int time_limit = 0;      // control steps per episode; 0 = the task's own (1000)
  bool reference_quality = false;  // 640x480 buffer + 4x MSAA, downscaled (as dm_control)
  bool shadows = true;
  // Distraction: "none" or a mode of `hrssm train --distraction` (video, color_easy, ...).
  std::string distraction = "none";
  // Frames for the video/image modes: a file, a folder, or "procedural[:K]" (no files needed).
  std::string distraction_source = "procedural";
  bool distraction_color = false;  // video mode: colour frames (other modes are always colour)
  std::string distraction_key;       // background rule (segmentation, blue, green); "" = the mode's
  std::string distraction_playback;  // stream, episode or sequence; "" = the mode's default
  double difficulty = 0.1;         // camera / distracting_cs scale in (0, 1]
  int threads = 0;                 // worker threads; 0 = min(num_envs, hardware cores)
};

struct ActionSpec {
  int dim = 0;             // floats per env per step
  float minimum = -1.0f;   // every component is clipped to [minimum, maximum]
  float maximum = 1.0f;
};

struct ObservationSpec {
  int height = 0, width = 0, channels = 3;  // the uint8 frame
  int state_dim = 0;                        // the task's proprioceptive state (states())
};

// The task names `hrssm tasks` lists (e.g. cartpole_swingup, walker_walk).
std::vector<std::string> task_names();
// The action spec of a task, without building a renderer.
ActionSpec task_action_spec(const std::string& task);

class EnvPool {
 public:
  // Builds num_envs envs of `task` (throws for an unknown task or bad options).
  EnvPool(const std::string& task, const EnvOptions& options, int num_envs, uint64_t seed);
  ~EnvPool();
  EnvPool(EnvPool&&) noexcept;
  EnvPool& operator=(EnvPool&&) noexcept;

  int size() const;
  const std::string& task() const;
  ActionSpec action_spec() const;
  ObservationSpec observation_spec() const;

  // Starts a new episode in every env / in env i (from the env's own random stream).
  void reset();
  void reset(int i);
  // actions: size() * action_spec().dim floats, row i for env i.
  void step(const float* actions);

  // The latest time step of every env, row i = env i; valid until the next reset or step.
  const std::vector<uint8_t>& images() const;    // size() * H*W*3
  const std::vector<float>& rewards() const;     // 0 on a reset step
  const std::vector<float>& discounts() const;   // 0 after a terminal step, else 1
  const std::vector<uint8_t>& is_first() const;  // 1 on the step a reset produced
  const std::vector<uint8_t>& is_last() const;   // 1 at the end of an episode (time limit or terminal)
  const std::vector<uint8_t>& is_terminal() const;
  const std::vector<double>& states() const;     // size() * state_dim

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrssm
