// What the fidelity tests share: owning pointers to MuJoCo models and data, the
// relative difference of two arrays, and the comparison of the compiled fields every
// robot has (sizes, options, bodies, joints, dofs, actuators) between the project's
// model and a reference model.
#pragma once

#include <mujoco/mujoco.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>

#include "deep/envs/tasks.hpp"

namespace mice::deep::test {

using ModelPtr = std::unique_ptr<mjModel, decltype(&mj_deleteModel)>;
using DataPtr = std::unique_ptr<mjData, decltype(&mj_deleteData)>;

/// Compiles an MJCF file (load_mjcf) into an owning pointer.
inline ModelPtr load_model(const std::string& path) {
  return ModelPtr(load_mjcf(path), &mj_deleteModel);
}

/// Largest relative difference |a - b| / max(1, |a|, |b|) over n entries.
inline double max_rel_diff(const mjtNum* a, const mjtNum* b, int n) {
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double scale = std::max({1.0, std::abs(a[i]), std::abs(b[i])});
    worst = std::max(worst, std::abs(a[i] - b[i]) / scale);
  }
  return worst;
}

/// Compares one array field of the models `ours` and `ref` (in scope) to a relative 1e-12.
#define MICE_SAME_FIELD(field, count)                                                   \
  do {                                                                                  \
    INFO(#field);                                                                       \
    CHECK(::mice::deep::test::max_rel_diff(ours->field, ref->field, (count)) <= 1e-12); \
  } while (0)

/// Checks the compiled fields every robot has: sizes, solver options, body masses,
/// inertias and frames, joint types and frames, qpos0, dof damping, armature and
/// friction loss, actuator transmissions, gears and control ranges (relative 1e-12).
/// The tests add what their models have besides (tendons, sensors, geoms).
inline void check_common_fields(const mjModel* ours, const mjModel* ref) {
  // sizes
  REQUIRE(ours->nq == ref->nq);
  REQUIRE(ours->nv == ref->nv);
  REQUIRE(ours->nu == ref->nu);
  REQUIRE(ours->nbody == ref->nbody);
  REQUIRE(ours->njnt == ref->njnt);
  REQUIRE(ours->ngeom == ref->ngeom);

  // options
  CHECK(ours->opt.timestep == ref->opt.timestep);
  CHECK(ours->opt.integrator == ref->opt.integrator);
  CHECK(ours->opt.solver == ref->opt.solver);
  CHECK(ours->opt.iterations == ref->opt.iterations);
  MICE_SAME_FIELD(opt.gravity, 3);

  // bodies: masses, inertias, frames
  MICE_SAME_FIELD(body_mass, ours->nbody);
  MICE_SAME_FIELD(body_inertia, 3 * ours->nbody);
  MICE_SAME_FIELD(body_pos, 3 * ours->nbody);
  MICE_SAME_FIELD(body_quat, 4 * ours->nbody);
  MICE_SAME_FIELD(body_ipos, 3 * ours->nbody);
  MICE_SAME_FIELD(body_iquat, 4 * ours->nbody);
  for (int b = 0; b < ours->nbody; ++b) CHECK(ours->body_parentid[b] == ref->body_parentid[b]);

  // joints and dofs
  for (int j = 0; j < ours->njnt; ++j) {
    CHECK(ours->jnt_type[j] == ref->jnt_type[j]);
    CHECK(ours->jnt_limited[j] == ref->jnt_limited[j]);
    CHECK(ours->jnt_bodyid[j] == ref->jnt_bodyid[j]);
  }
  MICE_SAME_FIELD(jnt_pos, 3 * ours->njnt);
  MICE_SAME_FIELD(jnt_axis, 3 * ours->njnt);
  MICE_SAME_FIELD(qpos0, ours->nq);
  MICE_SAME_FIELD(dof_armature, ours->nv);
  MICE_SAME_FIELD(dof_damping, ours->nv);
  MICE_SAME_FIELD(dof_frictionloss, ours->nv);

  // actuators
  for (int a = 0; a < ours->nu; ++a) {
    CHECK(ours->actuator_trnid[2 * a] == ref->actuator_trnid[2 * a]);
    CHECK(ours->actuator_ctrllimited[a] == ref->actuator_ctrllimited[a]);
  }
  MICE_SAME_FIELD(actuator_gear, 6 * ours->nu);
  MICE_SAME_FIELD(actuator_ctrlrange, 2 * ours->nu);
}

}  // namespace mice::deep::test
