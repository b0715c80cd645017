// PandaController: ManiSkill2's `pd_ee_delta_pose` arm controller plus the gripper's joint
// position controller, on MuJoCo (the ManiSkill2 task notes, maniskill-tasks.md §3).
//
// Per control step (set_action): the 7-D action becomes a TCP target pose relative to the
// measured TCP pose, in the TCP frame (§3.1, §3.2: ±0.1 m per axis, a rotation vector of norm
// <= 0.1 rad), inverse kinematics turns it into 7 arm joint targets (damped least squares on
// mj_jacSite, joint limits ignored as in the reference, the best iterate kept), and the arm
// holds its current joint positions when the IK does not converge. The gripper target is
// 0.015 + 0.025 a[6] m for both fingers.
// Per physics substep (substep): joint PD + gravity compensation (§3.3). The PD is MuJoCo's:
// position actuators with Kp 1000 and a force limit of 100, the damping Kd 100 is joint damping
// (integrated implicitly by the Euler integrator, which the 15 g fingers need at 2 ms; PhysX
// clamps the damping part too, MuJoCo does not: §8.3). The compensation writes qfrc_bias
// (gravity + Coriolis/centrifugal of the robot's own links, SAPIEN's passive force) into
// qfrc_applied of the 9 robot DoFs; a carried cube is not compensated, as in the reference.
//
// IK choice: the reference's CLIK takes steps of 0.1 of the damped least-squares update for up
// to 100 iterations (§3.2); we take full steps (Newton on the same damped normal equations),
// which reach the same 1e-4 tolerance in ~3-5 iterations instead of ~70, with the same cap,
// tolerance, damping and hold-still fallback (docs/tasks.md "Manipulation tasks").
#pragma once

#include <array>

#include <mujoco/mujoco.h>

namespace hrssm::env::manip {

struct IkOptions {
  int max_iterations = 100;  // §3.2 (ManiSkill2 passes 100)
  double tolerance = 1e-4;   // ||e|| of the 6-D pose error (m, rad)
  double damping = 1e-6;     // lambda of (J J^T + lambda I)
  double step = 1.0;         // fraction of the update applied per iteration (reference: 0.1)
};

// A TCP pose in world coordinates: position and quaternion (w, x, y, z).
struct Pose {
  std::array<double, 3> pos{};
  std::array<double, 4> quat{1, 0, 0, 0};
};

class PandaController {
 public:
  // §3.1 scaling.
  static constexpr double kPosScale = 0.1;  // m per unit action
  static constexpr double kRotScale = 0.1;  // rad for a unit rotation vector
  static constexpr double kGripperMid = 0.015, kGripperHalfRange = 0.025;

  // Resolves the robot's joints, DoFs, actuators and the TCP site; owns a scratch mjData for IK.
  explicit PandaController(const mjModel* m, IkOptions ik = {});
  ~PandaController();
  PandaController(const PandaController&) = delete;
  PandaController& operator=(const PandaController&) = delete;

  // Reset: the drive targets become the current joint positions (§2.2 "controller reset").
  void reset(mjData* d) const;
  // One control step: the action (7 values in [-1, 1]) -> actuator controls of d.
  // Returns whether the IK converged (false: the arm holds its current joint positions).
  bool set_action(const mjModel* m, mjData* d, const float* action);
  // Sets the arm targets for a world TCP pose; false (and the arm holds) when the IK fails.
  bool set_tcp_target(const mjModel* m, mjData* d, const Pose& target);
  // The gripper target of a[6] (§3.1), written to both finger actuators.
  void set_gripper(mjData* d, double a6) const;
  static double gripper_target(double a6) { return kGripperMid + kGripperHalfRange * a6; }
  // Before each physics substep: gravity/Coriolis compensation of the robot DoFs (§3.3).
  void compensate(const mjModel* m, mjData* d) const;

  // The measured TCP pose and the target of an action from it (§3.2 step 1-3).
  Pose tcp_pose(const mjData* d) const;
  Pose delta_target(const Pose& current, const float* action) const;
  // The last IK result (for tests): joint solution, iterations and final error norm.
  const std::array<double, 7>& last_solution() const { return solution_; }
  int last_iterations() const { return iterations_; }
  double last_error() const { return error_; }
  int tcp_site() const { return tcp_site_; }
  int qpos_adr(int joint) const { return qpos_adr_[joint]; }
  int dof_adr(int joint) const { return dof_adr_[joint]; }

 private:
  bool solve_ik(const mjModel* m, const mjData* d, const Pose& target);
  void pose_error(const Pose& target, double e[6]) const;  // of scratch_'s kinematics
  void hold_arm(mjData* d) const;

  IkOptions ik_;
  mjData* scratch_ = nullptr;
  int tcp_site_ = -1;
  std::array<int, 9> qpos_adr_{}, dof_adr_{}, actuator_{};
  std::array<double, 7> solution_{};
  int iterations_ = 0;
  double error_ = 0.0;
};

}  // namespace hrssm::env::manip
