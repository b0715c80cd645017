// Distracting Control Suite camera distraction (docs/tasks.md §5c "Camera", Appendix B).
//
// Camera 0 moves on a sphere around its look-at point: a clipped random walk of its spherical
// position (r, h, v) and of its roll, set up at every reset and updated at reset and on every
// 2nd control step. The pose is written into d->cam_xpos[0] / d->cam_xmat[0] right before each
// render (MuJoCo's own forward would overwrite it). Seeded from the run seed (the reference's
// DCS is not).
#pragma once

#include <array>

#include "common/rng.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

// Difficulty-scaled constants (dynamic DCS).
struct CameraScales {
  double vertical_delta, horizontal_delta, roll_delta;  // pi/2 * s
  double vel_std, max_vel;                               // 0.1 s, 0.4 s
  double roll_std, max_roll_vel;                         // pi/300 s, pi/50 s
  double max_zoom_in, max_zoom_out;                      // 0.5 s, 1.5 s
  static CameraScales at(double difficulty);
};

using Vec3 = std::array<double, 3>;

// (r, h, v) with x = r sin v cos h, y = r sin v sin h, z = r cos v.
Vec3 to_spherical(const Vec3& p);
Vec3 to_cartesian(const Vec3& rhv);

// Row-major rotations used for the camera orientation.
using Mat3 = std::array<double, 9>;
Mat3 lookat_no_roll(const Vec3& target, const Vec3& pos);    // upper-quadrant domains
Mat3 lookat_axis_angle(const Vec3& target, const Vec3& pos); // reacher
Mat3 mat_mul(const Mat3& a, const Mat3& b);
Mat3 rot_z(double angle);

class DcsCameraHook : public env::VisualHook {
 public:
  // limit_to_upper_quadrant: true except for reacher.
  DcsCameraHook(double difficulty, bool limit_to_upper_quadrant, uint64_t seed);

  void reseed(uint64_t seed) override { rng_.reseed(seed); }
  void on_reset(env::Physics& p) override;
  void on_control_step(env::Physics& p, int count) override;
  void before_render(env::Physics& p, render::SceneRenderer& renderer) override;

  // State for tests: current spherical position and roll, and their limits.
  Vec3 rhv() const { return rhv_; }
  double roll() const { return roll_; }
  Vec3 lo() const { return lo_; }
  Vec3 hi() const { return hi_; }
  Vec3 start_rhv() const { return start_; }
  const Vec3& position() const { return pos_; }
  const Mat3& xmat() const { return xmat_; }

 private:
  void update(env::Physics& p);
  Vec3 subtree_com(const env::Physics& p) const;

  bool ready_ = false;  // set up by the first reset
  CameraScales k_;
  bool upper_quadrant_;
  Rng rng_;
  bool trackcom_ = false;
  double dist_ = 0;       // camera to body-1 CoM at setup
  Vec3 lookat_{};         // fixed cameras: look-at point stored at setup
  Vec3 start_{}, lo_{}, hi_{}, rhv_{}, vel_{};
  double roll_ = 0, roll_vel_ = 0, vel_scale_ = 1;
  Vec3 pos_{};
  Mat3 xmat_{};
};

}  // namespace hrssm::distract
