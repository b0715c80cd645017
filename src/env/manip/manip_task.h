// ManipTask: the shared base of the Panda manipulation tasks (lift_cube, turn_faucet;
// the ManiSkill2 task notes, maniskill-tasks.md). It owns the scene around the task's objects (the
// Panda of env/manip/panda.h, an invisible ground, the two lights and base_camera of §4.1 and
// §6.1), the pd_ee_delta_pose controller (env/manip/panda_controller.h) and the contact queries
// the rewards need (the grasp check of §4.4).
//
// Timing (§1): 7-D actions, control at 20 Hz on 500 Hz physics (25 substeps of 2 ms), 100
// control steps per episode, no termination. Each substep: gravity compensation, then MuJoCo's
// step; after the last substep the constraint forces of the final state are computed, so the
// contact forces the grasp check reads belong to the current contacts (§4.4, §8.6).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "env/manip/panda.h"
#include "env/manip/panda_controller.h"
#include "env/task.h"

namespace hrssm::env::manip {

// Points on a body's collision boxes, in the body frame, for the faucet's surface distance.
using PointCloud = std::vector<std::array<double, 3>>;

// A manipulation task is its own Controller (the Env drives it through controller()).
class ManipTask : public Task, public Controller {
 public:
  double control_timestep() const override { return 0.05; }  // §1: 20 Hz
  Controller& controller() override { return *this; }
  int action_dim(const mjModel* m) const override { return 7; }
  void apply_action(Physics& p, const float* action) override;
  void advance(Physics& p, int n_sub_steps) override;
  void bind(const mjModel* m) override;

  const PandaController& panda_controller() const { return *controller_; }
  // Whether the last set_action's IK converged.
  bool last_ik_ok() const { return last_ik_ok_; }
  // World positions of the TCP and of the finger link origins (§4.3 g = their distance).
  const double* tcp_pos(const Physics& p) const;
  const double* left_finger_pos(const Physics& p) const { return p.d->xpos + 3 * left_finger_; }
  const double* right_finger_pos(const Physics& p) const { return p.d->xpos + 3 * right_finger_; }
  int left_finger_body() const { return left_finger_; }
  int right_finger_body() const { return right_finger_; }

  // §4.4 check_grasp: both fingers feel a contact force from `body` of at least 5e-4 N (impulse
  // 1e-6 N s over one 2 ms substep) within max_angle degrees of their opening direction.
  bool check_grasp(const Physics& p, int body, double max_angle_deg = 30.0) const;
  // Sum of the contact forces `other` exerts on `body`, in world coordinates.
  static void contact_force_on(const Physics& p, int body, int other, double out[3]);

 protected:
  // §1: 100 control steps at action repeat 1, a success metric, `images` by default (§6.2); DCS
  // modes draw no floor (alpha 0) and keep the camera walk in the upper quadrant.
  static TaskTraits manip_traits(double bisim_reward_scale);
  // The full model: scene + Panda + the task's bodies and assets.
  static std::string scene_mjcf(const std::string& model_name, const VisualStyle& style,
                                const std::string& object_assets, const std::string& object_bodies);
  // §2.2 reset: robot qpos (9), zero velocity, controller targets = qpos.
  void reset_robot(Physics& p, const std::array<double, 9>& qpos) const;
  // The robot's 9 joint positions and velocities, the TCP position (observation prefix).
  void observe_robot(const Physics& p, std::vector<double>& out) const;
  // Max |qvel| over the 7 arm joints (the "robot static" part of §4.5).
  double max_arm_speed(const Physics& p) const;
  // §5.3 reward point clouds: n points uniformly by area on the box geoms of `body`.
  static PointCloud sample_box_surfaces(const mjModel* m, int body, int n, Rng& rng);
  // Minimum distance between two clouds placed at their bodies' current poses.
  static double cloud_distance(const Physics& p, int body_a, const PointCloud& a, int body_b, const PointCloud& b);

  // The position part of an action that moves the TCP by `world_delta` (m) in one step,
  // gain-scaled and clipped to [-1, 1]: a[0:3] = gain R_tcp^T delta / 0.1 (§3.2's TCP frame).
  void move_action(const Physics& p, const double world_delta[3], double gain, float* a) const;

  virtual void bind_objects(const mjModel* m) = 0;

 private:
  std::unique_ptr<PandaController> controller_;
  int left_finger_ = -1, right_finger_ = -1;
  bool last_ik_ok_ = true;
};

}  // namespace hrssm::env::manip
