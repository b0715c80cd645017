#include "distract/dcs_camera.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace hrssm::distract {

CameraScales CameraScales::at(double s) {
  CameraScales k;
  k.vertical_delta = k.horizontal_delta = k.roll_delta = M_PI / 2 * s;
  k.vel_std = 0.1 * s;
  k.max_vel = 0.4 * s;
  k.roll_std = M_PI / 300 * s;
  k.max_roll_vel = M_PI / 50 * s;
  k.max_zoom_in = 0.5 * s;
  k.max_zoom_out = 1.5 * s;
  return k;
}

Vec3 to_spherical(const Vec3& p) {
  const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  return {r, std::atan2(p[1], p[0]), std::atan2(std::sqrt(p[0] * p[0] + p[1] * p[1]), p[2])};
}

Vec3 to_cartesian(const Vec3& s) {
  return {s[0] * std::sin(s[2]) * std::cos(s[1]), s[0] * std::sin(s[2]) * std::sin(s[1]), s[0] * std::cos(s[2])};
}

Mat3 mat_mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}

Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

static Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}

static Vec3 normalized_delta(const Vec3& target, const Vec3& pos) {
  Vec3 d{target[0] - pos[0], target[1] - pos[1], target[2] - pos[2]};
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& x : d) x /= n;
  return d;
}

Mat3 lookat_no_roll(const Vec3& target, const Vec3& pos) {
  const Vec3 d = normalized_delta(target, pos);
  const double yaw = std::atan2(d[0], d[1]);
  // +pi/2: the camera looks along its local -z, so pitch 0 would look straight down.
  const double pitch = std::atan2(d[2], std::sqrt(d[0] * d[0] + d[1] * d[1])) + M_PI / 2;
  return mat_mul(rot_z(-yaw), rot_x(pitch));
}

Mat3 lookat_axis_angle(const Vec3& target, const Vec3& pos) {
  const Vec3 d = normalized_delta(target, pos);
  // axis = (0,0,-1) x d; sin = |axis| before normalising, cos = d . (0,0,-1).
  Vec3 a{d[1], -d[0], 0.0};
  const double sin_t = std::sqrt(a[0] * a[0] + a[1] * a[1]);
  const double cos_t = -d[2];
  for (double& x : a) x /= sin_t + 1e-4;
  const Mat3 k{0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0};
  const Mat3 k2 = mat_mul(k, k);
  Mat3 r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) r[i] += sin_t * k[i] + (1 - cos_t) * k2[i];
  return r;
}

DcsCameraHook::DcsCameraHook(double difficulty, bool limit_to_upper_quadrant, uint64_t seed)
    : k_(CameraScales::at(difficulty)), upper_quadrant_(limit_to_upper_quadrant), rng_(seed) {}

Vec3 DcsCameraHook::subtree_com(const env::Physics& p) const {
  const double* c = p.d->subtree_com + 3;  // body 1: the first body after the world
  return {c[0], c[1], c[2]};
}

void DcsCameraHook::on_reset(env::Physics& p) {
  const mjModel* m = p.m;
  if (m->ncam < 1 || m->nbody < 2) throw UsageError("camera distraction: the task has no camera 0 or no body 1");
  const int mode = m->cam_mode[0];
  if (mode != mjCAMLIGHT_FIXED && mode != mjCAMLIGHT_TRACKCOM)
    throw UsageError("camera distraction: camera 0 must be fixed or trackcom");
  trackcom_ = mode == mjCAMLIGHT_TRACKCOM;
  const Vec3 cam{p.d->cam_xpos[0], p.d->cam_xpos[1], p.d->cam_xpos[2]};
  const Vec3 com = subtree_com(p);
  dist_ = std::sqrt(std::pow(cam[0] - com[0], 2) + std::pow(cam[1] - com[1], 2) + std::pow(cam[2] - com[2], 2));
  const double* xm = p.d->cam_xmat;  // optical axis = -(third column)
  for (int i = 0; i < 3; ++i) lookat_[i] = cam[i] - dist_ * xm[3 * i + 2];
  const Vec3 start = trackcom_ ? Vec3{cam[0] - com[0], cam[1] - com[1], cam[2] - com[2]} : cam;
  start_ = to_spherical(start);
  const double r0 = start_[0], h0 = start_[1], v0 = start_[2];
  lo_ = {std::max(r0 - r0 * k_.max_zoom_in, 0.0), h0 - k_.horizontal_delta, v0 - k_.vertical_delta};
  hi_ = {r0 + r0 * k_.max_zoom_out, h0 + k_.horizontal_delta, v0 + k_.vertical_delta};
  if (upper_quadrant_) {
    hi_[2] = std::min(hi_[2], M_PI / 2);
    lo_[2] = std::max(lo_[2], 0.0);
    hi_[1] = std::min(hi_[1], 0.0);
    lo_[1] = std::max(lo_[1], -M_PI);
  }
  vel_scale_ = r0 / 4;
  ready_ = true;
  // Draw order of the reference: h, v, r, roll, then the velocities.
  rhv_[1] = rng_.uniform(lo_[1], hi_[1]);
  rhv_[2] = rng_.uniform(lo_[2], hi_[2]);
  rhv_[0] = rng_.uniform(lo_[0], hi_[0]);
  roll_ = rng_.uniform(-k_.roll_delta, k_.roll_delta);
  Vec3 dir{rng_.normal(), rng_.normal(), rng_.normal()};
  const double n = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  const double speed = rng_.uniform(0.0, k_.max_vel);  // not scaled by r0/4 here (reference)
  for (int i = 0; i < 3; ++i) vel_[i] = dir[i] / n * speed;
  roll_vel_ = rng_.uniform(-k_.max_roll_vel, k_.max_roll_vel);
  update(p);
}

void DcsCameraHook::on_control_step(env::Physics& p, int count) {
  if (ready_ && count % 2 == 0) update(p);
}

void DcsCameraHook::update(env::Physics& p) {
  const double c = vel_scale_;
  for (double& v : vel_) v += rng_.normal() * k_.vel_std * c;
  roll_vel_ += rng_.normal() * k_.roll_std;
  const double speed = std::sqrt(vel_[0] * vel_[0] + vel_[1] * vel_[1] + vel_[2] * vel_[2]);
  if (speed > k_.max_vel * c)
    for (double& v : vel_) v *= k_.max_vel * c / speed;
  roll_vel_ = std::clamp(roll_vel_, -k_.max_roll_vel, k_.max_roll_vel);

  const Vec3 q_old = to_cartesian(rhv_);
  Vec3 next = to_spherical({q_old[0] + vel_[0], q_old[1] + vel_[1], q_old[2] + vel_[2]});
  for (int i = 0; i < 3; ++i) next[i] = std::clamp(next[i], lo_[i], hi_[i]);
  const Vec3 q_new = to_cartesian(next);
  for (int i = 0; i < 3; ++i) vel_[i] = q_new[i] - q_old[i];  // clipping absorbs velocity
  rhv_ = next;
  const double roll_new = std::clamp(roll_ + roll_vel_, -k_.roll_delta, k_.roll_delta);
  roll_vel_ = roll_new - roll_;
  roll_ = roll_new;

  Vec3 target = lookat_;
  if (trackcom_) {
    const Vec3 com = subtree_com(p);
    for (int i = 0; i < 3; ++i) {
      pos_[i] = q_new[i] + com[i];
      // Agent-relative look-at from MuJoCo's freshly computed (undistracted) camera pose.
      target[i] = p.d->cam_xpos[i] - dist_ * p.d->cam_xmat[3 * i + 2];
    }
  } else {
    pos_ = q_new;
  }
  const Mat3 r = upper_quadrant_ ? lookat_no_roll(target, pos_) : lookat_axis_angle(target, pos_);
  xmat_ = mat_mul(r, rot_z(roll_));
}

void DcsCameraHook::before_render(env::Physics& p, render::SceneRenderer&) {
  if (!ready_) return;
  for (int i = 0; i < 3; ++i) p.d->cam_xpos[i] = pos_[i];
  for (int i = 0; i < 9; ++i) p.d->cam_xmat[i] = xmat_[i];
}

}  // namespace hrssm::distract
