// Cartpole domain: cartpole_balance and cartpole_swingup (one pole, smooth reward).
//
// Implements docs/tasks.md:
//   1.1-1.5  shared visual/asset block (common_assets_xml), explicit limited/ctrllimited;
//   2 table  timestep 0.01, RK4, control timestep = timestep (1 substep), 1000 control steps;
//   2.3      model (floor, two rails, cart on a limited slider with the softer limit solref,
//            pole class with damping 2e-6 and explicit masses), light, cameras "fixed" (id 0)
//            and "lookatcart", the two initialisations, the smooth reward and the observations
//            [cart_x, pole zz, pole xz, qvel(2)].
// Deviations: <statistic extent="4.18" center="0 0 1"> is written explicitly (the 2.2.2 automatic
// value, rounded as the spec gives it). Body masses are explicit, so only the pole's inertia
// depends on MuJoCo's capsule formula; 2.2.2's exact capsule inertia is used.
#include <cmath>
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string cartpole_mjcf(const VisualStyle& style) {
  return std::string(R"(<mujoco model="cart-pole">
  <option timestep="0.01" integrator="RK4">
    <flag contact="disable" energy="enable"/>
  </option>
  <statistic extent="4.18" center="0 0 1"/>
)") + common_assets_xml(style) +
         R"(
  <default>
    <default class="pole">
      <joint type="hinge" axis="0 1 0" damping="2e-6"/>
      <geom type="capsule" fromto="0 0 0 0 0 1" size="0.045" material="self" mass="0.1"/>
    </default>
  </default>
  <worldbody>
    <light name="light" pos="0 0 6"/>
    <camera name="fixed" pos="0 -4 1" zaxis="0 -1 0"/>
    <camera name="lookatcart" mode="targetbody" target="cart" pos="0 -2 2"/>
    <geom name="floor" type="plane" pos="0 0 -0.05" size="4 4 0.2" material="grid"/>
    <geom name="rail1" type="capsule" fromto="-2 0.07 1 2 0.07 1" size="0.02" material="decoration"/>
    <geom name="rail2" type="capsule" fromto="-2 -0.07 1 2 -0.07 1" size="0.02" material="decoration"/>
    <body name="cart" pos="0 0 1">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-1.8 1.8"
             solreflimit="0.08 1" damping="5e-4"/>
      <geom name="cart" type="box" size="0.2 0.15 0.1" mass="1" material="self"/>
      <body name="pole_1" childclass="pole">
        <joint name="hinge_1"/>
        <geom name="pole_1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
)";
}

class Cartpole : public Task {
 public:
  explicit Cartpole(bool swing_up) : swing_up_(swing_up) {}

  std::string name() const override { return swing_up_ ? "cartpole_swingup" : "cartpole_balance"; }
  std::string domain() const override { return "cartpole"; }
  TaskTraits traits() const override { return dmc_traits(DcsTraits{0.3, true}); }
  std::string mjcf(const VisualStyle& style) const override { return cartpole_mjcf(style); }
  double control_timestep() const override { return 0.01; }

  void bind(const mjModel* m) override {
    slider_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "slider")];
    hinge_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "hinge_1")];
    hinge_dof_ = m->jnt_dofadr[element_id(m, mjOBJ_JOINT, "hinge_1")];
    pole_ = element_id(m, mjOBJ_BODY, "pole_1");
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    double* qpos = p.d->qpos;
    if (swing_up_) {
      // Hanging down with a little noise.
      qpos[slider_qpos_] = 0.01 * rng.normal();
      qpos[hinge_qpos_] = M_PI + 0.01 * rng.normal();
    } else {
      qpos[slider_qpos_] = rng.uniform(-0.1, 0.1);
      qpos[hinge_qpos_] = rng.uniform(-0.034, 0.034);
    }
    for (int i = 0; i < p.m->nv; ++i) p.d->qvel[i] = 0.01 * rng.normal();
  }

  double reward(const Physics& p) const override {
    const double upright = (pole_cosine(p) + 1.0) / 2.0;
    const double centered = (1.0 + tolerance(p.d->qpos[slider_qpos_], 0.0, 0.0, 2.0)) / 2.0;
    const double small_control =
        (4.0 + tolerance(p.d->ctrl[0], 0.0, 0.0, 1.0, Sigmoid::Quadratic, 0.0)) / 5.0;
    const double small_velocity = (1.0 + tolerance(p.d->qvel[hinge_dof_], 0.0, 0.0, 5.0)) / 2.0;
    return upright * small_control * small_velocity * centered;
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    // position: cart x, then the pole's (zz, xz) orientation entries; velocity: qvel.
    out.push_back(p.d->qpos[slider_qpos_]);
    out.push_back(pole_cosine(p));
    out.push_back(body_xmat(p, pole_, 0, 2));
    append(out, p.d->qvel, p.m->nv);
  }

 private:
  double pole_cosine(const Physics& p) const { return body_xmat(p, pole_, 2, 2); }

  bool swing_up_;
  int slider_qpos_ = 0, hinge_qpos_ = 1, hinge_dof_ = 1, pole_ = 2;
};

}  // namespace

static TaskRegistration reg_cartpole_balance("cartpole_balance",
                                             [] { return std::unique_ptr<Task>(new Cartpole(false)); });
static TaskRegistration reg_cartpole_swingup("cartpole_swingup",
                                             [] { return std::unique_ptr<Task>(new Cartpole(true)); });

void link_task_cartpole() {}

}  // namespace hrssm::env
