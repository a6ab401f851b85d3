// Fidelity of the project's model files (deep/envs/assets) against the reference
// Gymnasium files in ../shared/reference/gymnasium_mujoco_assets: the same compiled
// physical parameters and the same 200-step trajectory. Skips when the folder is absent.
#include <mujoco/mujoco.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "deep/envs/tasks.hpp"

using namespace mice::deep;

namespace {

const std::string kReferenceDir = MICE_SOURCE_DIR "/../shared/reference/gymnasium_mujoco_assets";

using ModelPtr = std::unique_ptr<mjModel, decltype(&mj_deleteModel)>;
using DataPtr = std::unique_ptr<mjData, decltype(&mj_deleteData)>;

ModelPtr load(const std::string& path) { return ModelPtr(load_mjcf(path), &mj_deleteModel); }

// Largest relative difference |a - b| / max(1, |a|, |b|) over n entries.
double max_rel_diff(const mjtNum* a, const mjtNum* b, int n) {
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double scale = std::max({1.0, std::abs(a[i]), std::abs(b[i])});
    worst = std::max(worst, std::abs(a[i] - b[i]) / scale);
  }
  return worst;
}

// Compares one array field of the two models to a relative 1e-12.
#define SAME_FIELD(field, count)                                    \
  do {                                                              \
    INFO(#field);                                                   \
    CHECK(max_rel_diff(ours->field, ref->field, (count)) <= 1e-12); \
  } while (0)

}  // namespace

TEST_CASE("project models match the reference models and trajectories", "[fidelity]") {
  if (!std::filesystem::exists(kReferenceDir)) {
    WARN("skipped: no reference folder at " << kReferenceDir);
    SUCCEED("skipped");
    return;
  }
  const char* files[] = {"hopper.xml", "walker2d.xml", "half_cheetah.xml",
                         "ant.xml",    "swimmer.xml",  "humanoid.xml"};
  const int frame_skip[] = {4, 4, 5, 5, 4, 5};
  for (int t = 0; t < 6; ++t) {
    const std::string file = files[t];
    SECTION(file) {
      ModelPtr ours = load(asset_dir() + "/" + file);
      ModelPtr ref = load(kReferenceDir + "/" + file);

      // sizes
      REQUIRE(ours->nq == ref->nq);
      REQUIRE(ours->nv == ref->nv);
      REQUIRE(ours->nu == ref->nu);
      REQUIRE(ours->nbody == ref->nbody);
      REQUIRE(ours->njnt == ref->njnt);
      REQUIRE(ours->ngeom == ref->ngeom);
      REQUIRE(ours->ntendon == ref->ntendon);

      // options
      CHECK(ours->opt.timestep == ref->opt.timestep);
      CHECK(ours->opt.integrator == ref->opt.integrator);
      CHECK(ours->opt.solver == ref->opt.solver);
      CHECK(ours->opt.iterations == ref->opt.iterations);
      CHECK(ours->opt.density == ref->opt.density);
      CHECK(ours->opt.viscosity == ref->opt.viscosity);
      SAME_FIELD(opt.gravity, 3);

      // bodies: masses, inertias, frames
      SAME_FIELD(body_mass, ours->nbody);
      SAME_FIELD(body_inertia, 3 * ours->nbody);
      SAME_FIELD(body_pos, 3 * ours->nbody);
      SAME_FIELD(body_quat, 4 * ours->nbody);
      SAME_FIELD(body_ipos, 3 * ours->nbody);
      SAME_FIELD(body_iquat, 4 * ours->nbody);
      for (int b = 0; b < ours->nbody; ++b) CHECK(ours->body_parentid[b] == ref->body_parentid[b]);

      // joints and dofs
      for (int j = 0; j < ours->njnt; ++j) {
        CHECK(ours->jnt_type[j] == ref->jnt_type[j]);
        CHECK(ours->jnt_limited[j] == ref->jnt_limited[j]);
        CHECK(ours->jnt_bodyid[j] == ref->jnt_bodyid[j]);
      }
      SAME_FIELD(jnt_range, 2 * ours->njnt);
      SAME_FIELD(jnt_pos, 3 * ours->njnt);
      SAME_FIELD(jnt_axis, 3 * ours->njnt);
      SAME_FIELD(jnt_stiffness, ours->njnt);
      SAME_FIELD(jnt_margin, ours->njnt);
      SAME_FIELD(jnt_solref, mjNREF * ours->njnt);
      SAME_FIELD(jnt_solimp, mjNIMP * ours->njnt);
      SAME_FIELD(qpos0, ours->nq);
      SAME_FIELD(qpos_spring, ours->nq);
      SAME_FIELD(dof_armature, ours->nv);
      SAME_FIELD(dof_damping, ours->nv);
      SAME_FIELD(dof_frictionloss, ours->nv);

      // geoms: shape, placement, contact parameters
      for (int g = 0; g < ours->ngeom; ++g) {
        CHECK(ours->geom_type[g] == ref->geom_type[g]);
        CHECK(ours->geom_bodyid[g] == ref->geom_bodyid[g]);
        CHECK(ours->geom_condim[g] == ref->geom_condim[g]);
        // collision filter: no geom of swimmer collides in either file
        const bool ours_collides = ours->geom_contype[g] != 0 || ours->geom_conaffinity[g] != 0;
        if (file != "swimmer.xml" || ours_collides) {
          CHECK(ours->geom_contype[g] == ref->geom_contype[g]);
          CHECK(ours->geom_conaffinity[g] == ref->geom_conaffinity[g]);
        }
      }
      SAME_FIELD(geom_size, 3 * ours->ngeom);
      SAME_FIELD(geom_pos, 3 * ours->ngeom);
      SAME_FIELD(geom_quat, 4 * ours->ngeom);
      SAME_FIELD(geom_friction, 3 * ours->ngeom);
      SAME_FIELD(geom_margin, ours->ngeom);
      SAME_FIELD(geom_gap, ours->ngeom);
      SAME_FIELD(geom_solref, mjNREF * ours->ngeom);
      SAME_FIELD(geom_solimp, mjNIMP * ours->ngeom);

      // actuators
      for (int a = 0; a < ours->nu; ++a) {
        CHECK(ours->actuator_trnid[2 * a] == ref->actuator_trnid[2 * a]);
        CHECK(ours->actuator_ctrllimited[a] == ref->actuator_ctrllimited[a]);
      }
      SAME_FIELD(actuator_gear, 6 * ours->nu);
      SAME_FIELD(actuator_ctrlrange, 2 * ours->nu);

      // 200 environment steps under the same sinusoidal controls, from qpos0
      DataPtr d_ours(mj_makeData(ours.get()), &mj_deleteData);
      DataPtr d_ref(mj_makeData(ref.get()), &mj_deleteData);
      double worst = 0.0;
      for (int step = 0; step < 200; ++step) {
        for (int a = 0; a < ours->nu; ++a) {
          const double u = std::sin(0.05 * step * (a + 1) + a);
          d_ours->ctrl[a] = u;
          d_ref->ctrl[a] = u;
        }
        for (int k = 0; k < frame_skip[t]; ++k) {
          mj_step(ours.get(), d_ours.get());
          mj_step(ref.get(), d_ref.get());
        }
        worst = std::max(worst, max_rel_diff(d_ours->qpos, d_ref->qpos, ours->nq));
        worst = std::max(worst, max_rel_diff(d_ours->qvel, d_ref->qvel, ours->nv));
      }
      INFO("largest relative qpos/qvel difference over 200 steps: " << worst);
      CHECK(worst <= 1e-9);
    }
  }
}
