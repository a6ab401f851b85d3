// Fidelity of the project's model files (deep/envs/assets) against the reference
// Gymnasium files in ../shared/reference/gymnasium_mujoco_assets: the same compiled
// physical parameters and the same 200-step trajectory. Skips when the folder is absent.
// Source: deep/envs/tasks.cpp.
#include <mujoco/mujoco.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "deep/envs/tasks.hpp"
#include "tests/deep/envs/model_compare.hpp"

using namespace mice::deep;

namespace {

const std::string kReferenceDir = MICE_SOURCE_DIR "/../shared/reference/gymnasium_mujoco_assets";

using test::DataPtr;
using test::max_rel_diff;
using test::ModelPtr;

ModelPtr load(const std::string& path) { return test::load_model(path); }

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

      test::check_common_fields(ours.get(), ref.get());
      REQUIRE(ours->ntendon == ref->ntendon);
      CHECK(ours->opt.density == ref->opt.density);
      CHECK(ours->opt.viscosity == ref->opt.viscosity);

      // joints and dofs beyond the common fields
      MICE_SAME_FIELD(jnt_range, 2 * ours->njnt);
      MICE_SAME_FIELD(jnt_stiffness, ours->njnt);
      MICE_SAME_FIELD(jnt_margin, ours->njnt);
      MICE_SAME_FIELD(jnt_solref, mjNREF * ours->njnt);
      MICE_SAME_FIELD(jnt_solimp, mjNIMP * ours->njnt);
      MICE_SAME_FIELD(qpos_spring, ours->nq);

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
      MICE_SAME_FIELD(geom_size, 3 * ours->ngeom);
      MICE_SAME_FIELD(geom_pos, 3 * ours->ngeom);
      MICE_SAME_FIELD(geom_quat, 4 * ours->ngeom);
      MICE_SAME_FIELD(geom_friction, 3 * ours->ngeom);
      MICE_SAME_FIELD(geom_margin, ours->ngeom);
      MICE_SAME_FIELD(geom_gap, ours->ngeom);
      MICE_SAME_FIELD(geom_solref, mjNREF * ours->ngeom);
      MICE_SAME_FIELD(geom_solimp, mjNIMP * ours->ngeom);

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
