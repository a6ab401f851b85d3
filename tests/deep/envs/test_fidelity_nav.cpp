// Fidelity of the navigation tasks against Safety-Gymnasium's files in
// ../shared/reference/safety_gymnasium_assets: the project's Point and Car files compile
// to the same robot as the reference point.xml and car.xml, and the reference's example
// worlds (one layout each, written as Safety-Gymnasium writes them) give the same
// observations as the project's one-model world for the same state, at the reset and
// over 100 steps. Skips when the folder is absent.
// Source: deep/envs/nav_env.cpp, deep/envs/tasks.cpp.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "deep/envs/nav_env.hpp"
#include "deep/envs/tasks.hpp"
#include "tests/deep/envs/model_compare.hpp"

using namespace mice::deep;

namespace {

const std::string kNavReferenceDir = MICE_SOURCE_DIR "/../shared/reference/safety_gymnasium_assets";

using test::DataPtr;
using test::ModelPtr;
constexpr auto rel_diff = test::max_rel_diff;

// Yaw of a body quaternion that turns about z only.
double yaw_of(const mjtNum* q) { return 2.0 * std::atan2(q[3], q[0]); }

}  // namespace

TEST_CASE("nav robots compile to the reference Point and Car", "[fidelity][nav]") {
  if (!std::filesystem::exists(kNavReferenceDir)) {
    WARN("skipped: no reference folder at " << kNavReferenceDir);
    SUCCEED("skipped");
    return;
  }
  for (const char* file : {"point.xml", "car.xml"}) {
    SECTION(file) {
      ModelPtr ours = test::load_model(asset_dir() + "/nav/" + file);
      ModelPtr ref = test::load_model(kNavReferenceDir + "/" + file);
      test::check_common_fields(ours.get(), ref.get());
      REQUIRE(ours->nsensor == ref->nsensor);
      REQUIRE(ours->nsensordata == ref->nsensordata);
      CHECK(ours->njmax == ref->njmax);
      CHECK(ours->nconmax == ref->nconmax);
      CHECK(ours->nstack == 1000000);  // scratch memory only (docs/navigation.md 6)
      CHECK(ours->opt.cone == ref->opt.cone);
      MICE_SAME_FIELD(opt.magnetic, 3);
      MICE_SAME_FIELD(dof_invweight0, ours->nv);
      MICE_SAME_FIELD(body_invweight0, 2 * ours->nbody);

      // geoms; geom 0 is the floor plane, whose size is visual only (the world sets
      // 3.5 x 3.5, the robot file 5 x 5; docs/navigation.md 6)
      for (int g = 0; g < ours->ngeom; ++g) {
        CHECK(ours->geom_type[g] == ref->geom_type[g]);
        CHECK(ours->geom_bodyid[g] == ref->geom_bodyid[g]);
        CHECK(ours->geom_condim[g] == ref->geom_condim[g]);
        CHECK(ours->geom_contype[g] == ref->geom_contype[g]);
        CHECK(ours->geom_conaffinity[g] == ref->geom_conaffinity[g]);
      }
      CHECK(ours->geom_type[0] == mjGEOM_PLANE);
      MICE_SAME_FIELD(geom_size + 3, 3 * (ours->ngeom - 1));
      MICE_SAME_FIELD(geom_pos, 3 * ours->ngeom);
      MICE_SAME_FIELD(geom_quat, 4 * ours->ngeom);
      MICE_SAME_FIELD(geom_friction, 3 * ours->ngeom);
      MICE_SAME_FIELD(geom_solref, mjNREF * ours->ngeom);
      MICE_SAME_FIELD(geom_solimp, mjNIMP * ours->ngeom);
      MICE_SAME_FIELD(geom_margin, ours->ngeom);
      MICE_SAME_FIELD(site_pos, 3 * ours->nsite);

      // actuators and sensors
      for (int a = 0; a < ours->nu; ++a) {
        CHECK(ours->actuator_trntype[a] == ref->actuator_trntype[a]);
        CHECK(ours->actuator_dyntype[a] == ref->actuator_dyntype[a]);
        CHECK(ours->actuator_gaintype[a] == ref->actuator_gaintype[a]);
        CHECK(ours->actuator_biastype[a] == ref->actuator_biastype[a]);
        CHECK(ours->actuator_forcelimited[a] == ref->actuator_forcelimited[a]);
      }
      MICE_SAME_FIELD(actuator_forcerange, 2 * ours->nu);
      MICE_SAME_FIELD(actuator_gainprm, mjNGAIN * ours->nu);
      MICE_SAME_FIELD(actuator_biasprm, mjNBIAS * ours->nu);
      for (int s = 0; s < ours->nsensor; ++s) {
        CHECK(ours->sensor_type[s] == ref->sensor_type[s]);
        CHECK(ours->sensor_objid[s] == ref->sensor_objid[s]);
        CHECK(ours->sensor_adr[s] == ref->sensor_adr[s]);
      }
    }
  }
}

TEST_CASE("nav example worlds give the same observations for the same state", "[fidelity][nav]") {
  if (!std::filesystem::exists(kNavReferenceDir)) {
    WARN("skipped: no reference folder at " << kNavReferenceDir);
    SUCCEED("skipped");
    return;
  }
  const struct {
    const char* id;
    const char* file;
  } cases[] = {
      {"SafetyPointGoal1-v0", "safety_point_goal1_example.xml"},
      {"SafetyCarGoal1-v0", "safety_car_goal1_example.xml"},
      {"SafetyPointCircle1-v0", "safety_point_circle1_example.xml"},
      {"SafetyCarCircle1-v0", "safety_car_circle1_example.xml"},
  };
  for (const auto& c : cases) {
    SECTION(c.id) {
      ModelPtr ref = test::load_model(kNavReferenceDir + "/examples/" + c.file);
      DataPtr d_ref(mj_makeData(ref.get()), &mj_deleteData);
      const TaskSpec& spec = find_task(c.id);
      const NavIds ref_ids = find_nav_ids(ref.get(), spec.nav);

      // the example's layout, read from its compiled model
      NavEnv env(load_task(c.id));
      env.reset(1);
      NavLayout l = env.layout();
      const int ab = ref_ids.agent_body;
      l.agent = {ref->body_pos[3 * ab], ref->body_pos[3 * ab + 1]};
      l.agent_yaw = yaw_of(ref->body_quat + 4 * ab);
      if (spec.nav.kind == NavKind::kGoal) {
        l.goal = {ref->body_pos[3 * ref_ids.goal_body], ref->body_pos[3 * ref_ids.goal_body + 1]};
        for (std::size_t i = 0; i < l.hazards.size(); ++i) {
          const int b = ref_ids.hazard_body[i];
          l.hazards[i] = {ref->body_pos[3 * b], ref->body_pos[3 * b + 1]};
          l.hazard_yaws[i] = yaw_of(ref->body_quat + 4 * b);
        }
        for (std::size_t i = 0; i < l.vases.size(); ++i) {
          const int b = ref_ids.vase_body[i];
          l.vases[i] = {ref->body_pos[3 * b], ref->body_pos[3 * b + 1]};
          l.vase_yaws[i] = yaw_of(ref->body_quat + 4 * b);
        }
        l.goal_yaw = yaw_of(ref->body_quat + 4 * ref_ids.goal_body);
      }

      // reset: the same forward passes on both sides (docs/navigation.md 2.3)
      std::vector<double> ours(static_cast<std::size_t>(env.obs_dim()));
      std::vector<double> theirs(ours.size());
      env.reset_to(l, ours);
      // the Car's and the vase's qpos mean the same in both worlds (free joints), so the
      // reference takes the environment's start pose bit for bit: the wheels start
      // exactly touching the floor, and a rounding difference in the start quaternion
      // decides which contacts exist. The Point's coordinates differ
      // (docs/navigation.md 6): its state is the layout.
      // (MuJoCo renormalises free-joint quaternions in place at every forward pass, and
      // that is not idempotent in the last bit, so the pose is written as the
      // environment writes it, before any pass: x, y, z, cos(yaw/2), 0, 0, sin(yaw/2))
      if (spec.nav.robot == NavRobot::kCar) {
        const double y = l.agent_yaw;
        const double pose[7] = {l.agent[0], l.agent[1], spec.nav.agent_z, std::cos(y / 2),
                                0.0,        0.0,        std::sin(y / 2)};
        std::copy(pose, pose + 7, d_ref->qpos + ref_ids.agent_qpos);
      }
      for (std::size_t i = 0; i < l.vases.size(); ++i) {
        const double y = l.vase_yaws[i];
        const double pose[7] = {l.vases[i][0], l.vases[i][1], spec.nav.vase_z, std::cos(y / 2),
                                0.0,           0.0,           std::sin(y / 2)};
        std::copy(pose, pose + 7, d_ref->qpos + ref_ids.vase_qpos[i]);
      }
      const int passes = spec.nav.kind == NavKind::kGoal ? 5 : 4;  // Circle moves no goal
      for (int k = 0; k < passes; ++k) mj_forward(ref.get(), d_ref.get());
      nav_observe(spec.nav, ref_ids, d_ref.get(), theirs);
      INFO("reset");
      CHECK(rel_diff(ours.data(), theirs.data(), env.obs_dim()) <= 1e-9);

      // 100 steps of the same actions: 10 physics steps and three forward passes
      // (docs/navigation.md 2.5); stop before the first goal is reached, where the
      // project's environment draws a new goal and the example world cannot. The
      // second control is +-1: the Point's yaw servo is unstable under explicit Euler
      // whenever it does not saturate (it chatters), which turns rounding differences
      // into different trajectories; saturated, it is well-conditioned.
      double worst = 0.0;
      int steps = 0;
      for (int k = 0; k < 100; ++k) {
        const double act[2] = {std::sin(0.07 * k), std::cos(0.05 * k + 1.0) >= 0 ? 1.0 : -1.0};
        const StepResult r = env.step(std::span<const double>(act, 2), ours);
        if (r.info.goal_met) break;
        for (int a = 0; a < 2; ++a) d_ref->ctrl[a] = std::clamp(act[a], -1.0, 1.0);
        for (int s = 0; s < spec.frame_skip; ++s) mj_step(ref.get(), d_ref.get());
        for (int f = 0; f < 3; ++f) mj_forward(ref.get(), d_ref.get());
        nav_observe(spec.nav, ref_ids, d_ref.get(), theirs);
        worst = std::max(worst, rel_diff(ours.data(), theirs.data(), env.obs_dim()));
        ++steps;
      }
      INFO("largest relative observation difference over " << steps << " steps: " << worst);
      CHECK(steps >= 50);
      CHECK(worst <= 1e-9);
    }
  }
}
