#include "env/manip/manip_task.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "env/task_util.h"

namespace hrssm::env::manip {

std::string ManipTask::scene_mjcf(const std::string& model_name, const VisualStyle& style,
                                  const std::string& object_assets, const std::string& object_bodies) {
  // §3.3 [rec]: 2 ms Euler steps. §6.1: base_camera looks at (0, 0, 0.3) from (0.2, -0.4, 0.4)
  // with fovy 90; extent 1 makes znear 0.01 m. §4.1: no table and an unrendered ground plane
  // (geom group 3 is not drawn, so it counts as sky: the background shows through); lights
  // directional (1, 1, -1) and (0, 0, -1), no shadows (ambient comes from the shared headlight).
  return fmt::format(R"(<mujoco model="{name}">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="Euler" impratio="10" cone="elliptic"/>
  <statistic extent="1" center="0 0 0.2"/>
{common}{panda_materials}{object_assets}
  <default>{panda_defaults}
    <default class="object">
      <geom contype="{oct}" conaffinity="{oca}" friction="1 0.005 0.0001"/>
    </default>
  </default>
  <worldbody>
    <light name="light_diag" directional="true" dir="1 1 -1" diffuse=".5 .5 .5" castshadow="false"/>
    <light name="light_top" directional="true" dir="0 0 -1" diffuse=".5 .5 .5" castshadow="false"/>
    <camera name="base_camera" pos="0.2 -0.4 0.4" xyaxes="0.89443 0.44721 0 -0.09759 0.19518 0.97590" fovy="90"/>
    <geom name="ground" class="object" type="plane" size="2 2 0.1" group="3"/>
{panda}{objects}
  </worldbody>
{actuators}</mujoco>
)",
                     fmt::arg("name", model_name), fmt::arg("common", common_assets_xml(style)),
                     fmt::arg("panda_materials", panda_materials_xml()), fmt::arg("object_assets", object_assets),
                     fmt::arg("panda_defaults", panda_defaults_xml()), fmt::arg("oct", kObjectContype),
                     fmt::arg("oca", kObjectConaffinity), fmt::arg("panda", panda_body_xml()),
                     fmt::arg("objects", object_bodies), fmt::arg("actuators", panda_actuator_xml()));
}

TaskTraits ManipTask::manip_traits(double bisim_reward_scale) {
  TaskTraits t;
  t.time_limit_steps = 100;
  t.default_action_repeat = 1;
  t.has_success = true;
  t.default_distraction = "images";
  t.dcs = DcsTraits{0.0, true};
  t.bisim_reward_scale = bisim_reward_scale;
  return t;
}

void ManipTask::bind(const mjModel* m) {
  controller_ = std::make_unique<PandaController>(m);
  left_finger_ = element_id(m, mjOBJ_BODY, kLeftFingerBody);
  right_finger_ = element_id(m, mjOBJ_BODY, kRightFingerBody);
  bind_objects(m);
}

void ManipTask::apply_action(Physics& p, const float* action) {
  last_ik_ok_ = controller_->set_action(p.m, p.d, action);
}

void ManipTask::advance(Physics& p, int n) {
  // The state holds mj_step1's results on entry (reset forward or the previous advance).
  for (int i = 0; i < n; ++i) {
    controller_->compensate(p.m, p.d);
    mj_step2(p.m, p.d);
    mj_step1(p.m, p.d);
  }
  // Constraint forces of the final contacts (what the next substep applies) for check_grasp.
  controller_->compensate(p.m, p.d);
  mj_fwdActuation(p.m, p.d);
  mj_fwdAcceleration(p.m, p.d);
  mj_fwdConstraint(p.m, p.d);
}

const double* ManipTask::tcp_pos(const Physics& p) const {
  return p.d->site_xpos + 3 * controller_->tcp_site();
}

void ManipTask::reset_robot(Physics& p, const std::array<double, 9>& qpos) const {
  for (int i = 0; i < kRobotJoints; ++i) {
    p.d->qpos[controller_->qpos_adr(i)] = qpos[i];
    p.d->qvel[controller_->dof_adr(i)] = 0.0;
  }
  controller_->reset(p.d);
}

void ManipTask::observe_robot(const Physics& p, std::vector<double>& out) const {
  for (int i = 0; i < kRobotJoints; ++i) out.push_back(p.d->qpos[controller_->qpos_adr(i)]);
  for (int i = 0; i < kRobotJoints; ++i) out.push_back(p.d->qvel[controller_->dof_adr(i)]);
  append(out, tcp_pos(p), 3);
}

void ManipTask::move_action(const Physics& p, const double world_delta[3], double gain, float* a) const {
  const double* R = p.d->site_xmat + 9 * controller_->tcp_site();
  double local[3];
  mju_mulMatTVec(local, R, world_delta, 3, 3);
  for (int k = 0; k < 3; ++k)
    a[k] = static_cast<float>(std::clamp(gain * local[k] / PandaController::kPosScale, -1.0, 1.0));
}

double ManipTask::max_arm_speed(const Physics& p) const {
  double v = 0.0;
  for (int i = 0; i < kArmJoints; ++i) v = std::max(v, std::abs(p.d->qvel[controller_->dof_adr(i)]));
  return v;
}

void ManipTask::contact_force_on(const Physics& p, int body, int other, double out[3]) {
  out[0] = out[1] = out[2] = 0.0;
  for (int i = 0; i < p.d->ncon; ++i) {
    const mjContact& c = p.d->contact[i];
    const int b1 = p.m->geom_bodyid[c.geom1], b2 = p.m->geom_bodyid[c.geom2];
    const bool body_is_2 = b2 == body && b1 == other;
    if (!body_is_2 && !(b1 == body && b2 == other)) continue;
    // mj_contactForce: the force in the contact frame (rows of c.frame: normal, tangents);
    // the normal points from geom1 to geom2, so this is the force geom1 exerts on geom2.
    double local[6], world[3];
    mj_contactForce(p.m, p.d, i, local);
    mju_mulMatTVec(world, c.frame, local, 3, 3);
    const double sign = body_is_2 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k) out[k] += sign * world[k];
  }
}

bool ManipTask::check_grasp(const Physics& p, int body, double max_angle_deg) const {
  constexpr double kMinForce = 1e-6 / 0.002;  // §4.4: 1e-6 N s over one substep
  const double cos_max = std::cos(max_angle_deg * M_PI / 180.0);
  for (int side = 0; side < 2; ++side) {
    const int finger = side == 0 ? left_finger_ : right_finger_;
    double f[3];
    contact_force_on(p, finger, body, f);
    const double norm = mju_norm3(f);
    if (norm < kMinForce) return false;
    // Opening direction: +y of the left finger, -y of the right one (columns of xmat).
    const double s = side == 0 ? 1.0 : -1.0;
    const double* R = p.d->xmat + 9 * finger;
    const double open[3] = {s * R[1], s * R[4], s * R[7]};
    if (mju_dot3(f, open) / norm < cos_max) return false;
  }
  return true;
}

PointCloud ManipTask::sample_box_surfaces(const mjModel* m, int body, int n, Rng& rng) {
  // Faces of every box geom of the body, drawn by area, then a uniform point on the face.
  struct Face { int geom, axis; double sign, area; };
  std::vector<Face> faces;
  double total = 0.0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_BOX) continue;
    const double* h = m->geom_size + 3 * g;
    for (int axis = 0; axis < 3; ++axis) {
      const double area = 4.0 * h[(axis + 1) % 3] * h[(axis + 2) % 3];
      for (double sign : {-1.0, 1.0}) faces.push_back({g, axis, sign, area});
      total += 2.0 * area;
    }
  }
  PointCloud cloud;
  if (faces.empty()) return cloud;
  cloud.reserve(n);
  for (int i = 0; i < n; ++i) {
    double u = rng.uniform() * total;
    size_t f = 0;
    while (f + 1 < faces.size() && u >= faces[f].area) u -= faces[f++].area;
    const Face& face = faces[f];
    const double* h = m->geom_size + 3 * face.geom;
    double local[3];
    local[face.axis] = face.sign * h[face.axis];
    for (int k = 1; k < 3; ++k) {
      const int a = (face.axis + k) % 3;
      local[a] = rng.uniform(-h[a], h[a]);
    }
    double mat[9], in_body[3];
    mju_quat2Mat(mat, m->geom_quat + 4 * face.geom);
    mju_rotVecMat(in_body, local, mat);
    cloud.push_back({in_body[0] + m->geom_pos[3 * face.geom], in_body[1] + m->geom_pos[3 * face.geom + 1],
                     in_body[2] + m->geom_pos[3 * face.geom + 2]});
  }
  return cloud;
}

namespace {

void to_world(const Physics& p, int body, const PointCloud& cloud, std::vector<double>& out) {
  out.resize(3 * cloud.size());
  const double* R = p.d->xmat + 9 * body;
  const double* t = p.d->xpos + 3 * body;
  for (size_t i = 0; i < cloud.size(); ++i) {
    mju_rotVecMat(out.data() + 3 * i, cloud[i].data(), R);
    for (int k = 0; k < 3; ++k) out[3 * i + k] += t[k];
  }
}

}  // namespace

double ManipTask::cloud_distance(const Physics& p, int body_a, const PointCloud& a, int body_b, const PointCloud& b) {
  // §5.3 [rec]: the brute-force minimum over all pairs (squared distances, one sqrt).
  thread_local std::vector<double> wa, wb;
  to_world(p, body_a, a, wa);
  to_world(p, body_b, b, wb);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i) {
    const double* x = wa.data() + 3 * i;
    for (size_t j = 0; j < b.size(); ++j) {
      const double* y = wb.data() + 3 * j;
      const double dx = x[0] - y[0], dy = x[1] - y[1], dz = x[2] - y[2];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
  }
  return std::sqrt(best);
}

}  // namespace hrssm::env::manip
