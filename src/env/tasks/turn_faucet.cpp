// Turn Faucet (turn_faucet, the reference's rms_turn_faucet): turn a faucet handle past 90 % of
// its range with the Panda.
//
// Implements the ManiSkill2 task notes (maniskill-tasks.md, kept outside this repository):
//   §5.1  faucet [approx]: PartNet-Mobility 5021 is not available, so the spec's proposal: a
//         fixed root at (0.1, 0, 0); a static base (cylinder r 0.025 from z -0.059 to 0.045) and
//         a spout (r 0.012 toward -y to y = -0.20); the handle (`link_0`, the switch): a lever
//         box 0.10 x 0.02 x 0.012 m plus a hub, density 8000, on a vertical hinge through the
//         base centre. Our choices: the pivot at z = 0.06 (the lever spans z 0.054..0.066, under
//         the bbox top 0.067 and clear of the spout), the lever pointing toward the robot (-x)
//         at angle 0, so turning "on" (+angle about +z) swings its tip toward -y;
//         range [0, pi/2], damping 2.0, frictionloss 0.02 N m for PhysX's friction 0.1;
//   §5.2  deterministic reset: QPOS_HIGH, handle at qmin; target = qmin + 0.9 (qmax - qmin)
//         (read from the model); 256 reward points by area on the handle's collision boxes and
//         256 on each finger's boxes, drawn from the episode's stream;
//   §5.3  dense reward: 10 once past the target; else (1 - tanh 5D) + 3 (1 - tanh 2 max(Delta, 0))
//         + 5 s tanh(2 (Delta - Delta_prev)), D the point-cloud distance handle <-> fingers;
//         Delta_prev is the Delta of the last non-successful step (updated before each control
//         step from the state the step starts in, which equals the reference's update order);
//   §5.4  success: Delta < 0 (info only);
//   §1    bisimulation reward scale 2 / 10.
// Observation (state): robot qpos(9), qvel(9), TCP(3), handle angle, angle velocity, Delta, D.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "env/manip/manip_task.h"
#include "env/task_util.h"

namespace hrssm::env {
namespace {

using manip::ManipTask;

constexpr int kCloudPoints = 256;  // §5.2 per body

class TurnFaucet : public ManipTask {
 public:
  std::string name() const override { return "turn_faucet"; }
  std::string domain() const override { return "turn_faucet"; }
  TaskTraits traits() const override { return manip_traits(/*bisim_reward_scale=*/2.0 / 10.0); }  // §1

  std::string mjcf(const VisualStyle& style) const override {
    // §5.1 render material: #AAAAAA metallic (linear 0.41 grey; we give the sRGB-looking value).
    return scene_mjcf("turn_faucet", style, R"(
  <asset>
    <material name="faucet" rgba=".67 .67 .67 1" specular="1" shininess=".6" reflectance=".2"/>
  </asset>
)",
                      R"(
    <body name="faucet" pos="0.1 0 0">
      <geom name="faucet_base" class="object" type="cylinder" fromto="0 0 -0.059 0 0 0.045" size="0.025" material="faucet"/>
      <geom name="faucet_spout" class="object" type="capsule" fromto="0 -0.02 0.04 0 -0.2 0.04" size="0.012" material="faucet"/>
      <body name="faucet_handle" pos="0 0 0.06">
        <joint name="faucet_handle" type="hinge" axis="0 0 1" limited="true" range="0 1.5707963267948966"
               damping="2" frictionloss="0.02"/>
        <geom name="handle_hub" class="object" type="box" size="0.015 0.015 0.006" density="8000" material="faucet"/>
        <geom name="handle_lever" class="object" type="box" pos="-0.05 0 0" size="0.05 0.01 0.006" density="8000" material="faucet"/>
      </body>
    </body>)");
  }

  void bind_objects(const mjModel* m) override {
    handle_ = element_id(m, mjOBJ_BODY, "faucet_handle");
    const int j = element_id(m, mjOBJ_JOINT, "faucet_handle");
    handle_qpos_ = m->jnt_qposadr[j];
    handle_dof_ = m->jnt_dofadr[j];
    // §5.2: init at qmin; target at 90 % of the range (pi/2 past init when unlimited).
    const bool limited = m->jnt_limited[j];
    init_angle_ = limited ? m->jnt_range[2 * j] : 0.0;
    target_angle_ = limited ? init_angle_ + 0.9 * (m->jnt_range[2 * j + 1] - init_angle_) : M_PI / 2;
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    reset_robot(p, manip::kQposHigh);
    p.d->qpos[handle_qpos_] = init_angle_;
    p.d->qvel[handle_dof_] = 0.0;
    prev_delta_ = target_angle_ - init_angle_;
    handle_cloud_ = sample_box_surfaces(p.m, handle_, kCloudPoints, rng);
    left_cloud_ = sample_box_surfaces(p.m, left_finger_body(), kCloudPoints, rng);
    right_cloud_ = sample_box_surfaces(p.m, right_finger_body(), kCloudPoints, rng);
  }

  void advance(Physics& p, int n_sub_steps) override {
    const double delta = remaining(p);
    if (delta >= 0) prev_delta_ = delta;  // a successful step leaves last_angle_diff (§5.3)
    ManipTask::advance(p, n_sub_steps);
  }

  double reward(const Physics& p) const override {
    const double delta = remaining(p);
    if (delta < 0) return 10.0;
    const double reach = 1.0 - std::tanh(5.0 * finger_distance(p));
    const double angle = 3.0 * (1.0 - std::tanh(2.0 * std::max(delta, 0.0)));
    const double sign = delta > 0 ? -1.0 : 1.0;
    const double turn = 5.0 * sign * std::tanh(2.0 * (delta - prev_delta_));
    return reach + angle + turn;
  }

  bool success(const Physics& p) const override { return remaining(p) < 0; }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    observe_robot(p, out);
    out.push_back(p.d->qpos[handle_qpos_]);
    out.push_back(p.d->qvel[handle_dof_]);
    out.push_back(remaining(p));
    out.push_back(finger_distance(p));
  }

  nlohmann::json reset_info(const Physics& p) const override {
    return {{"init_angle", init_angle_}, {"target_angle", target_angle_}};
  }


  // Close the gripper and go above a point 7 cm out on the lever, 3.5 cm on its "off" side (12
  // steps), descend to lever height (10 steps), then keep aiming 3 cm past the lever's face,
  // perpendicular to it, so the handle turns on (tip toward -y); closed loop on the angle.
  bool scripted_action(const Physics& p, int step, float* a) const override {
    std::fill(a, a + 7, 0.f);
    const double th = p.d->qpos[handle_qpos_];
    const double along[2] = {-std::cos(th), -std::sin(th)};  // pivot -> tip
    const double turn[2] = {std::sin(th), -std::cos(th)};    // the tip's direction when turning on
    const double* pivot = p.d->xpos + 3 * handle_;
    const double depth = step < 22 ? -0.035 : 0.03;
    double goal[3] = {0, 0, step < 12 ? pivot[2] + 0.06 : pivot[2]};
    for (int k = 0; k < 2; ++k) goal[k] = pivot[k] + 0.07 * along[k] + depth * turn[k];
    const double* tcp = tcp_pos(p);
    const double delta[3] = {goal[0] - tcp[0], goal[1] - tcp[1], goal[2] - tcp[2]};
    move_action(p, delta, 1.0, a);
    a[6] = -1.f;
    return true;
  }

 private:
  // §5.3 D: the minimum over both fingers of the handle-to-finger point-cloud distance.
  double finger_distance(const Physics& p) const {
    return std::min(cloud_distance(p, handle_, handle_cloud_, left_finger_body(), left_cloud_),
                    cloud_distance(p, handle_, handle_cloud_, right_finger_body(), right_cloud_));
  }
  double remaining(const Physics& p) const { return target_angle_ - p.d->qpos[handle_qpos_]; }

  int handle_ = -1, handle_qpos_ = 0, handle_dof_ = 0;
  double init_angle_ = 0.0, target_angle_ = 0.0, prev_delta_ = 0.0;
  manip::PointCloud handle_cloud_, left_cloud_, right_cloud_;
};

}  // namespace

static TaskRegistration reg_turn_faucet("turn_faucet", [] { return std::unique_ptr<Task>(new TurnFaucet()); });

void link_task_turn_faucet() {}

}  // namespace hrssm::env
