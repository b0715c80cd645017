// Lift Cube (lift_cube, the reference's rms_lift_cube): lift a 4 cm cube with the Panda.
//
// Implements the ManiSkill2 task notes (maniskill-tasks.md, kept outside this repository):
//   §4.1  scene: the Panda at (-0.615, 0, 0.05), a red 4 cm cube (density 1000: 0.064 kg), the
//         invisible ground; no goal site (the reference hides it from observations);
//   §4.2  deterministic reset: QPOS_LOW, cube at (0, 0, 0.02) unrotated, goal (0, 0, 0.3);
//   §4.3  dense reward: reaching tolerance(d, (0, 0.02), margin 0.615731, long_tail)
//         + [d < 0.02] 0.5 tolerance(g, (0, 0.04), margin 0.02, linear)
//         + [grasped]  5 tolerance(|0.3 - z|, (0, 0.025), margin 0.28, linear), in [0, 6.5];
//   §4.4  grasp check (ManipTask::check_grasp, 30 degrees);
//   §4.5  success: cube z >= 0.22 and max |arm qvel| <= 0.2 rad/s (info only);
//   §1    bisimulation reward scale 2 / 6.5.
// Observation (state; the agent sees pixels): robot qpos(9), qvel(9), TCP(3), cube pos(3),
// cube quat(4), cube - TCP(3).
// Approximations (docs/tasks.md "Manipulation tasks"): MuJoCo contacts (elliptic cone, impratio 10) for
// PhysX's; friction by max instead of average (§2.5 [rec]).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "env/manip/manip_task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

using manip::ManipTask;

constexpr double kCubeHalf = 0.02;                     // §4.1
constexpr double kGoal[3] = {0.0, 0.0, 0.3};           // §4.2
constexpr double kSuccessHeight = 0.2 + kCubeHalf;     // §4.5 goal_height + half size
constexpr double kStaticSpeed = 0.2;                   // §4.5 rad/s

// §4.3: reaching margin = |cube_init - base| = |(0, 0, 0.02) - (-0.615, 0, 0.05)|.
double reach_margin() {
  const double dx = 0.0 - manip::kPandaBasePos[0], dz = kCubeHalf - manip::kPandaBasePos[2];
  return std::hypot(dx, dz);
}

class LiftCube : public ManipTask {
 public:
  std::string name() const override { return "lift_cube"; }
  std::string domain() const override { return "lift_cube"; }
  TaskTraits traits() const override { return manip_traits(/*bisim_reward_scale=*/2.0 / 6.5); }  // §1

  std::string mjcf(const VisualStyle& style) const override {
    return scene_mjcf("lift_cube", style, R"(
  <asset>
    <material name="cube" rgba="1 0 0 1"/>
  </asset>
)",
                      R"(
    <body name="cube" pos="0 0 0.02">
      <freejoint name="cube"/>
      <geom name="cube" class="object" type="box" size="0.02 0.02 0.02" density="1000" material="cube"/>
    </body>)");
  }

  void bind_objects(const mjModel* m) override {
    cube_ = element_id(m, mjOBJ_BODY, "cube");
    cube_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "cube")];
    cube_dof_ = m->jnt_dofadr[element_id(m, mjOBJ_JOINT, "cube")];
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    reset_robot(p, manip::kQposLow);
    const double pose[7] = {0, 0, kCubeHalf, 1, 0, 0, 0};
    mju_copy(p.d->qpos + cube_qpos_, pose, 7);
    mju_zero(p.d->qvel + cube_dof_, 6);
  }

  double reward(const Physics& p) const override {
    const double* cube = cube_pos(p);
    const double d = distance(cube, tcp_pos(p));
    double r = tolerance(d, 0.0, kCubeHalf, reach_margin(), Sigmoid::LongTail);
    if (d < kCubeHalf) r += 0.5 * tolerance(distance(left_finger_pos(p), right_finger_pos(p)), 0.0, 0.04, 0.02, Sigmoid::Linear);
    if (check_grasp(p, cube_))
      r += 5.0 * tolerance(std::abs(kGoal[2] - cube[2]), 0.0, 0.025, kGoal[2] - kCubeHalf, Sigmoid::Linear);
    return r;
  }

  bool success(const Physics& p) const override {
    return cube_pos(p)[2] >= kSuccessHeight && max_arm_speed(p) <= kStaticSpeed;
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    observe_robot(p, out);
    append(out, cube_pos(p), 3);
    append(out, p.d->xquat + 4 * cube_, 4);
    const double* tcp = tcp_pos(p);
    const double* cube = cube_pos(p);
    const double rel[3] = {cube[0] - tcp[0], cube[1] - tcp[1], cube[2] - tcp[2]};
    append(out, rel, 3);
  }

  nlohmann::json reset_info(const Physics& p) const override {
    return {{"goal_pos", {kGoal[0], kGoal[1], kGoal[2]}}};
  }

  // Reach the cube with the gripper open (8 steps), close it (8 steps), then lift toward the
  // goal at half gain (the arm lags) and hold it there.
  bool scripted_action(const Physics& p, int step, float* a) const override {
    std::fill(a, a + 7, 0.f);
    const double* cube = cube_pos(p);
    const double* tcp = tcp_pos(p);
    if (step < 8) {
      const double to_cube[3] = {cube[0] - tcp[0], cube[1] - tcp[1], cube[2] - tcp[2]};
      move_action(p, to_cube, 1.0, a);
      a[6] = 1.f;
    } else if (step < 16) {
      a[6] = -1.f;
    } else {
      const double to_goal[3] = {kGoal[0] - tcp[0], kGoal[1] - tcp[1], kGoal[2] - tcp[2]};
      move_action(p, to_goal, 0.5, a);
      a[6] = -1.f;
    }
    return true;
  }

 private:
  const double* cube_pos(const Physics& p) const { return p.d->xpos + 3 * cube_; }
  static double distance(const double* a, const double* b) {
    return mju_dist3(a, b);
  }

  int cube_ = -1, cube_qpos_ = 0, cube_dof_ = 0;
};

}  // namespace

static TaskRegistration reg_lift_cube("lift_cube", [] { return std::unique_ptr<Task>(new LiftCube()); });

void link_task_lift_cube() {}

}  // namespace hrssm::env
