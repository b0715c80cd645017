// Shared helpers of the task files (src/env/tasks/*.cpp): the reset-time joint randomiser of
// docs/tasks.md §1.7 and small accessors for the mjModel/mjData quantities rewards and
// observations read. Kept out of src/env/tasks/ because every .cpp there must be a domain.
#pragma once

#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "common/rng.h"
#include "env/physics.h"

namespace hrssm::env {

// dm_control's randomize_limited_and_rotational_joints (docs/tasks.md §1.7). Joints in model order:
//   limited hinge/slide -> qpos ~ U(range_lo, range_hi);  unlimited hinge -> qpos ~ U(-pi, pi);
//   unlimited slide -> untouched (no draw).
// One draw per randomised joint, in joint order. Ball and free joints are not used by the tasks
// here and throw std::logic_error (naming the joint) rather than silently doing something else.
void randomize_limited_joints(const mjModel* m, mjData* d, Rng& rng);

// Element (row, col) of the row-major rotation matrix of body `body` (0..2 each).
inline double body_xmat(const Physics& p, int body, int row, int col) {
  return p.d->xmat[9 * body + 3 * row + col];
}
// World z of the body frame origin (xpos) and of the body CoM (xipos).
inline double body_z(const Physics& p, int body) { return p.d->xpos[3 * body + 2]; }
inline double body_com_z(const Physics& p, int body) { return p.d->xipos[3 * body + 2]; }

// Pointer to the sensordata block of sensor `sensor` (its dimension is m->sensor_dim[sensor]).
inline const double* sensor_data(const Physics& p, int sensor) {
  return p.d->sensordata + p.m->sensor_adr[sensor];
}

// Appends n values to an observation vector.
inline void append(std::vector<double>& out, const double* values, int n) {
  out.insert(out.end(), values, values + n);
}

// Formats numbers for MJCF attributes: "x y z" with enough digits to round-trip a double.
std::string xml_numbers(const double* values, int n);

}  // namespace hrssm::env
