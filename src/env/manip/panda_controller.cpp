#include "env/manip/panda_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "env/manip/panda.h"
#include "env/physics.h"

namespace hrssm::env::manip {

PandaController::PandaController(const mjModel* m, IkOptions ik) : ik_(ik) {
  tcp_site_ = element_id(m, mjOBJ_SITE, kTcpSite);
  for (int i = 0; i < kRobotJoints; ++i) {
    const int j = element_id(m, mjOBJ_JOINT, kPandaJointNames[i]);
    qpos_adr_[i] = m->jnt_qposadr[j];
    dof_adr_[i] = m->jnt_dofadr[j];
    actuator_[i] = element_id(m, mjOBJ_ACTUATOR, kPandaJointNames[i]);
  }
  scratch_ = mj_makeData(m);
}

PandaController::~PandaController() { mj_deleteData(scratch_); }

void PandaController::reset(mjData* d) const {
  for (int i = 0; i < kRobotJoints; ++i) d->ctrl[actuator_[i]] = d->qpos[qpos_adr_[i]];
}

Pose PandaController::tcp_pose(const mjData* d) const {
  Pose p;
  for (int k = 0; k < 3; ++k) p.pos[k] = d->site_xpos[3 * tcp_site_ + k];
  mju_mat2Quat(p.quat.data(), d->site_xmat + 9 * tcp_site_);
  return p;
}

Pose PandaController::delta_target(const Pose& cur, const float* a) const {
  // §3.2 frame "ee": p* = p + R dp, R* = R Exp(dtheta); dp = 0.1 a[0:3]; the rotation vector is
  // normalised when its norm exceeds 1, then scaled by 0.1 rad.
  double dp[3] = {kPosScale * a[0], kPosScale * a[1], kPosScale * a[2]};
  double r[3] = {a[3], a[4], a[5]};
  const double norm = mju_norm3(r);
  if (norm > 1.0) mju_scl3(r, r, 1.0 / norm);
  double mat[9], world_dp[3];
  mju_quat2Mat(mat, cur.quat.data());
  mju_rotVecMat(world_dp, dp, mat);
  Pose t;
  for (int k = 0; k < 3; ++k) t.pos[k] = cur.pos[k] + world_dp[k];
  const double angle = kRotScale * std::min(norm, 1.0);
  double dq[4] = {1, 0, 0, 0};
  if (angle > 0) mju_axisAngle2Quat(dq, r, angle);  // mju_axisAngle2Quat normalises the axis
  mju_mulQuat(t.quat.data(), cur.quat.data(), dq);
  return t;
}

void PandaController::pose_error(const Pose& target, double e[6]) const {
  // World-frame error of scratch_'s TCP: translation, then the rotation vector of R* R^T.
  for (int k = 0; k < 3; ++k) e[k] = target.pos[k] - scratch_->site_xpos[3 * tcp_site_ + k];
  double q[4], q_inv[4], q_err[4];
  mju_mat2Quat(q, scratch_->site_xmat + 9 * tcp_site_);
  mju_negQuat(q_inv, q);
  mju_mulQuat(q_err, target.quat.data(), q_inv);
  if (q_err[0] < 0) mju_scl(q_err, q_err, -1.0, 4);  // the short way round
  mju_quat2Vel(e + 3, q_err, 1.0);
}

bool PandaController::solve_ik(const mjModel* m, const mjData* d, const Pose& target) {
  // §3.2 step 4: damped least squares from the current qpos over the 7 arm joints (fingers and
  // every other joint fixed at their current values), joint limits ignored, best iterate kept.
  mju_copy(scratch_->qpos, d->qpos, m->nq);
  double jacp[3 * 64], jacr[3 * 64];  // 3 x nv; the manipulation models have nv <= 64
  if (m->nv > 64) throw std::logic_error("PandaController: model has more than 64 DoFs");
  double best_err = mjMAXVAL;
  std::array<double, 7> q{}, best{};
  for (int i = 0; i < kArmJoints; ++i) q[i] = best[i] = d->qpos[qpos_adr_[i]];
  iterations_ = 0;
  for (int it = 0;; ++it) {
    for (int i = 0; i < kArmJoints; ++i) scratch_->qpos[qpos_adr_[i]] = q[i];
    mj_kinematics(m, scratch_);
    mj_comPos(m, scratch_);
    double e[6];
    pose_error(target, e);
    const double err = mju_norm(e, 6);
    if (err < best_err) {
      best_err = err;
      best = q;
    }
    iterations_ = it;
    if (err < ik_.tolerance || it >= ik_.max_iterations) break;
    mj_jacSite(m, scratch_, jacp, jacr, tcp_site_);
    double J[6 * 7];
    for (int i = 0; i < kArmJoints; ++i) {
      for (int r = 0; r < 3; ++r) {
        J[r * 7 + i] = jacp[r * m->nv + dof_adr_[i]];
        J[(r + 3) * 7 + i] = jacr[r * m->nv + dof_adr_[i]];
      }
    }
    // dq = J^T (J J^T + lambda I)^-1 e
    double JJt[36], y[6];
    mju_mulMatMatT(JJt, J, J, 6, 7, 6);
    for (int r = 0; r < 6; ++r) JJt[7 * r] += ik_.damping;
    mju_cholFactor(JJt, 6, 0.0);
    mju_cholSolve(y, JJt, e, 6);
    double dq[7];
    mju_mulMatTVec(dq, J, y, 6, 7);
    for (int i = 0; i < kArmJoints; ++i) q[i] += ik_.step * dq[i];
  }
  solution_ = best;
  error_ = best_err;
  return best_err < ik_.tolerance;
}

void PandaController::hold_arm(mjData* d) const {
  for (int i = 0; i < kArmJoints; ++i) d->ctrl[actuator_[i]] = d->qpos[qpos_adr_[i]];
}

bool PandaController::set_tcp_target(const mjModel* m, mjData* d, const Pose& target) {
  if (!solve_ik(m, d, target)) {
    hold_arm(d);  // §3.2: on failure the targets are the current arm qpos
    return false;
  }
  for (int i = 0; i < kArmJoints; ++i) d->ctrl[actuator_[i]] = solution_[i];
  return true;
}

void PandaController::set_gripper(mjData* d, double a6) const {
  const double g = gripper_target(a6);
  d->ctrl[actuator_[7]] = g;
  d->ctrl[actuator_[8]] = g;
}

bool PandaController::set_action(const mjModel* m, mjData* d, const float* action) {
  set_gripper(d, action[6]);
  return set_tcp_target(m, d, delta_target(tcp_pose(d), action));
}

void PandaController::compensate(const mjModel* m, mjData* d) const {
  for (int i = 0; i < kRobotJoints; ++i) d->qfrc_applied[dof_adr_[i]] = d->qfrc_bias[dof_adr_[i]];
}

}  // namespace hrssm::env::manip
