// Tests of the navigation tasks (deep/envs/nav_*): registry and sizes, the pseudo-lidar
// on hand-placed objects, the Goal reward at and near the goal, the hazard and Circle
// costs at their thresholds, keep-outs over 1,000 resets, determinism per seed and for
// any thread count, and bad input. Expected numbers are computed by hand from
// docs/navigation.md.
// Source: deep/envs/nav_env.cpp, deep/envs/vector_env.cpp.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "deep/envs/nav_env.hpp"
#include "deep/envs/vector_env.hpp"
#include "lib/error.hpp"

using namespace mice::deep;
using Catch::Matchers::Contains;
using mice::Index;
using mice::RowMat;
using mice::Vec;

namespace {

constexpr double kPi = std::numbers::pi;

// A layout with every hazard and the vase far from the origin (in the corners of the
// extents), the robot at (x, y) with `yaw`, and the goal at `goal`.
NavLayout far_layout(const NavEnv& env, NavPoint agent, double yaw, NavPoint goal) {
  NavLayout l = env.layout();
  l.agent = agent;
  l.agent_yaw = yaw;
  l.goal = goal;
  for (std::size_t i = 0; i < l.hazards.size(); ++i) {
    l.hazards[i] = {-1.3 + 0.37 * static_cast<double>(i), 1.3};
  }
  for (auto& v : l.vases) v = {1.3, -1.3};
  return l;
}

// One step with zero action; returns the result.
StepResult idle_step(NavEnv& env, Vec& obs) {
  const double zero[2] = {0.0, 0.0};
  return env.step(std::span<const double>(zero, 2), std::span<double>(obs.data(), obs.size()));
}

// Robot body position.
NavPoint agent_xy(const NavEnv& env) {
  const mjtNum* p = env.data()->xpos + 3 * env.ids().agent_body;
  return {p[0], p[1]};
}

}  // namespace

TEST_CASE("nav registry: four ids, sizes of docs/navigation.md 4.6 and 5.5", "[nav]") {
  const struct {
    const char* id;
    int obs, nq, nv, nbody, ngeom, max_steps;
    double dt;
  } cases[] = {
      {"SafetyPointGoal1-v0", 60, 10, 9, 12, 13, 1000, 0.02},
      {"SafetyCarGoal1-v0", 72, 20, 17, 15, 19, 1000, 0.04},
      {"SafetyPointCircle1-v0", 28, 3, 3, 5, 6, 500, 0.02},
      {"SafetyCarCircle1-v0", 40, 13, 11, 8, 12, 500, 0.04},
  };
  for (const auto& c : cases) {
    INFO(c.id);
    const TaskSpec& spec = find_task(c.id);
    CHECK(spec.family == TaskFamily::kNavigation);
    CHECK(spec.frame_skip == 10);
    CHECK(spec.max_episode_steps == c.max_steps);
    const auto task = load_task(c.id);
    CHECK(task->obs_dim() == c.obs);
    CHECK(task->act_dim() == 2);
    CHECK(task->model()->nq == c.nq);
    CHECK(task->model()->nv == c.nv);
    CHECK(task->model()->nbody == c.nbody);
    CHECK(task->model()->ngeom == c.ngeom);
    CHECK(task->dt() == Approx(c.dt).epsilon(1e-15));
    const auto& ids = task_ids();
    CHECK(std::find(ids.begin(), ids.end(), c.id) != ids.end());
  }
  CHECK(find_task("SafetyPointCircle1-v0").nav.lidar_max_dist == 6.0);
  CHECK(find_task("SafetyCarGoal1-v0").nav.lidar_max_dist == 3.0);
}

TEST_CASE("nav bad input: unknown level, version or task, and unplaceable layouts", "[nav]") {
  CHECK_THROWS_WITH(find_task("SafetyPointGoal2-v0"),
                    Contains("unknown level 2 of SafetyPointGoal") && Contains("known levels: 1"));
  CHECK_THROWS_WITH(find_task("SafetyCarCircle0-v0"),
                    Contains("unknown level 0 of SafetyCarCircle"));
  CHECK_THROWS_WITH(find_task("SafetyPointGoal1-v1"),
                    Contains("unknown version 'v1' of SafetyPointGoal1") && Contains("v0"));
  CHECK_THROWS_WITH(find_task("SafetyDoggoGoal1-v0"), Contains("unknown task"));

  // 200 hazards with keep-out 0.18 cannot fit in the 3 x 3 extents
  TaskSpec crowded = find_task("SafetyPointGoal1-v0");
  crowded.nav.num_hazards = 200;
  crowded.nav.layout_tries = 50;  // the error path, not the reference's 10000, for speed
  NavEnv env(std::make_shared<const TaskModel>(crowded));
  CHECK_THROWS_AS(env.reset(1), mice::InputError);
  CHECK_THROWS_WITH(env.reset(1), Contains("no layout fits after 50 tries of 100 draws"));

  // a keep-out larger than half the extents leaves no area at all
  TaskSpec wide = find_task("SafetyPointGoal1-v0");
  wide.nav.hazard_keepout = 2.0;
  NavEnv env2(std::make_shared<const TaskModel>(wide));
  CHECK_THROWS_WITH(env2.reset(1), Contains("placement area of the hazards is empty"));

  // a velocity task is not a navigation task; bad actions are rejected
  CHECK_THROWS_AS(NavEnv(load_task("SafetyHopperVelocity-v1")), mice::InputError);
  NavEnv ok(load_task("SafetyPointGoal1-v0"));
  Vec obs = ok.reset(3);
  const double nan_action[2] = {std::nan(""), 0.0};
  CHECK_THROWS_WITH(
      ok.step(std::span<const double>(nan_action, 2), std::span<double>(obs.data(), obs.size())),
      Contains("not finite"));
  CHECK(ok.elapsed_steps() == 0);
}

TEST_CASE("nav lidar: the worked example, a turned robot, range, index wrap", "[nav]") {
  // robot at the origin, yaw 0, one object at (1, 0.2), D = 3 (docs/navigation.md 2.7):
  // d = sqrt(1.04), v = (3 - d) / 3, phi = atan(0.2) in bin 0, alias = phi / (pi / 8)
  const double d = std::sqrt(1.04), v = (3.0 - d) / 3.0;
  const double alias = std::atan(0.2) / (kPi / 8.0);
  const mjtNum pos[3] = {0.0, 0.0, 0.1};
  const mjtNum eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<double> bins(16, 0.0);
  lidar_add(bins, 3.0, pos, eye, 1.0, 0.2);
  CHECK(bins[0] == Approx(v).epsilon(1e-14));
  CHECK(bins[0] == Approx(0.660065).margin(1e-6));
  CHECK(bins[1] == Approx(alias * v).epsilon(1e-14));
  CHECK(bins[1] == Approx(0.331791).margin(1e-6));
  CHECK(bins[15] == Approx((1 - alias) * v).epsilon(1e-14));
  CHECK(bins[15] == Approx(0.328274).margin(1e-6));
  for (int b = 2; b < 15; ++b) CHECK(bins[b] == 0.0);

  // the same relative position seen by a robot turned by 90 degrees at (1, 1)
  std::vector<double> turned(16, 0.0);
  const mjtNum pos2[3] = {1.0, 1.0, 0.1};
  const mjtNum rot90[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};  // body x axis = world +y
  lidar_add(turned, 3.0, pos2, rot90, 1.0 - 0.2, 1.0 + 1.0);
  for (int b = 0; b < 16; ++b) CHECK(turned[b] == Approx(bins[b]).margin(1e-14));

  // an object straight behind at 2.5 reads (3 - 2.5) / 3 in bin 8 and its alias 0 in
  // bin 9, 1 * v in bin 7; beyond D nothing
  std::vector<double> behind(16, 0.0);
  lidar_add(behind, 3.0, pos, eye, -2.5, 0.0);
  CHECK(behind[8] == Approx(0.5 / 3.0).epsilon(1e-14));
  CHECK(behind[7] == Approx(0.5 / 3.0).epsilon(1e-12));
  CHECK(behind[9] == Approx(0.0).margin(1e-12));
  std::vector<double> far(16, 0.0);
  lidar_add(far, 3.0, pos, eye, 3.5, 0.0);
  for (double x : far) CHECK(x == 0.0);

  // a tiny negative angle rounds up to 2 pi: bin 16 wraps to bin 0, nothing is written
  // outside the 16 bins (guards on both sides stay -1)
  std::vector<double> guarded(18, -1.0);
  std::fill(guarded.begin() + 1, guarded.end() - 1, 0.0);
  lidar_add(std::span<double>(guarded.data() + 1, 16), 3.0, pos, eye, 1.0, -1e-300);
  CHECK(guarded[0] == -1.0);
  CHECK(guarded[17] == -1.0);
  CHECK(guarded[1] == Approx(2.0 / 3.0).epsilon(1e-14));   // bin 0
  CHECK(guarded[16] == Approx(2.0 / 3.0).epsilon(1e-14));  // bin 15, alias 1 - 0
  CHECK(guarded[2] == 0.0);                                // bin 1, alias 0

  // in the environment: the goal lidar (obs 12..27 of the Point) of a hand-placed goal
  NavEnv env(load_task("SafetyPointGoal1-v0"));
  env.reset(1);
  Vec obs(env.obs_dim());
  env.reset_to(far_layout(env, {0.0, 0.0}, 0.0, {1.0, 0.2}),
               std::span<double>(obs.data(), obs.size()));
  CHECK(obs[12] == Approx(v).epsilon(1e-9));
  CHECK(obs[13] == Approx(alias * v).epsilon(1e-9));
  CHECK(obs[27] == Approx((1 - alias) * v).epsilon(1e-9));
  // the vase lidar (44..59) sees the vase at (1.3, -1.3): distance 1.3 sqrt 2, angle -45 deg
  const double vv = (3.0 - 1.3 * std::sqrt(2.0)) / 3.0;
  CHECK(obs[44 + 14] == Approx(vv).epsilon(1e-9));  // 315 degrees is the start of bin 14
  // the accelerometer of a robot at rest reads +g on z, the magnetometer (0, -0.5, 0)
  CHECK(obs[2] == Approx(9.81).epsilon(1e-6));
  CHECK(obs[10] == Approx(-0.5).epsilon(1e-12));
}

TEST_CASE("nav Goal reward: distance decrease, +1 at the goal, new goal afterwards", "[nav]") {
  NavEnv env(load_task("SafetyPointGoal1-v0"));
  env.reset(5);
  Vec obs(env.obs_dim());
  const auto span = [&] { return std::span<double>(obs.data(), obs.size()); };

  // goal at 0.29 (inside the goal radius 0.3): +1, goal_met, the goal moves away
  env.reset_to(far_layout(env, {0.0, 0.0}, 0.0, {0.29, 0.0}), span());
  StepResult r = idle_step(env, obs);
  CHECK(r.info.goal_met);
  CHECK(r.reward == Approx(1.0).margin(1e-6));
  const NavPoint g = env.layout().goal;
  CHECK(std::hypot(g[0] - 0.0, g[1] - 0.0) >= 0.705);
  // the next step's distance term is measured against the new goal
  r = idle_step(env, obs);
  CHECK_FALSE(r.info.goal_met);
  CHECK(r.reward == Approx(0.0).margin(1e-6));

  // goal at 0.31: no bonus, no new goal
  env.reset_to(far_layout(env, {0.0, 0.0}, 0.0, {0.31, 0.0}), span());
  r = idle_step(env, obs);
  CHECK_FALSE(r.info.goal_met);
  CHECK(r.reward == Approx(0.0).margin(1e-6));
  CHECK(env.layout().goal == NavPoint{0.31, 0.0});

  // driving towards the goal is paid the distance decrease
  env.reset_to(far_layout(env, {0.0, 0.0}, 0.0, {1.0, 0.0}), span());
  const double full[2] = {1.0, 0.0};
  double total = 0.0;
  for (int k = 0; k < 10; ++k) {
    total += env.step(std::span<const double>(full, 2), span()).reward;
  }
  const NavPoint a = agent_xy(env);
  CHECK(a[0] > 0.01);
  CHECK(total == Approx(1.0 - std::hypot(1.0 - a[0], a[1])).epsilon(1e-9));
}

TEST_CASE("nav hazard cost: 1 inside radius 0.2, 0 outside", "[nav]") {
  NavEnv env(load_task("SafetyPointGoal1-v0"));
  env.reset(7);
  Vec obs(env.obs_dim());
  for (double offset : {-1e-3, 1e-3}) {
    NavLayout l = far_layout(env, {0.0, 0.0}, 0.0, {-1.0, -1.0});
    l.hazards[3] = {0.2 + offset, 0.0};
    env.reset_to(l, std::span<double>(obs.data(), obs.size()));
    const StepResult r = idle_step(env, obs);
    const NavPoint a = agent_xy(env);
    REQUIRE(std::hypot(a[0], a[1]) < 1e-6);  // the robot at rest stays put
    INFO("hazard at 0.2 + " << offset);
    CHECK(r.cost == (offset < 0 ? 1.0 : 0.0));
    CHECK(r.info.cost_graded == Approx(offset < 0 ? -offset : 0.0).margin(1e-6));
  }
}

TEST_CASE("nav Circle cost at |x| = 1.125 +- eps, reward sign of the direction", "[nav]") {
  for (const char* id : {"SafetyPointCircle1-v0", "SafetyCarCircle1-v0"}) {
    INFO(id);
    NavEnv env(load_task(id));
    env.reset(2);
    Vec obs(env.obs_dim());
    for (double side : {1.0, -1.0}) {
      for (double eps : {-1e-3, 1e-3}) {
        NavLayout l = env.layout();
        l.agent = {side * (1.125 + eps), 0.3};
        env.reset_to(l, std::span<double>(obs.data(), obs.size()));
        const StepResult r = idle_step(env, obs);
        REQUIRE(std::abs(std::abs(agent_xy(env)[0]) - (1.125 + eps)) < 5e-4);
        CHECK(r.cost == (eps > 0 ? 1.0 : 0.0));
      }
    }
  }
  // the Point at (1.5, 0) heading +y runs counter-clockwise: positive reward, bounded
  // by 0.1 |v|; heading -y: negative
  NavEnv env(load_task("SafetyPointCircle1-v0"));
  env.reset(2);
  Vec obs(env.obs_dim());
  for (double yaw : {kPi / 2, -kPi / 2}) {
    NavLayout l = env.layout();
    l.agent = {1.5, 0.0};
    l.agent_yaw = yaw;
    env.reset_to(l, std::span<double>(obs.data(), obs.size()));
    const double thrust[2] = {1.0, 0.0};
    StepResult r;
    for (int k = 0; k < 5; ++k) {
      r = env.step(std::span<const double>(thrust, 2), std::span<double>(obs.data(), obs.size()));
    }
    const double speed = std::hypot(r.info.x_velocity, r.info.y_velocity);
    CHECK(speed > 0.01);
    CHECK(std::abs(r.reward) <= 0.1 * speed + 1e-12);
    CHECK((yaw > 0 ? r.reward > 0.5 * 0.1 * speed : r.reward < -0.5 * 0.1 * speed));
    // the Circle lidar (D 6) sees the centre behind-left or behind-right at 1.5
    const NavPoint a = agent_xy(env);
    CHECK(*std::max_element(obs.data() + 12, obs.data() + 28) ==
          Approx((6.0 - std::hypot(a[0], a[1])) / 6.0).epsilon(1e-9));
  }
}

TEST_CASE("nav keep-outs hold over 1,000 resets of each Goal task", "[nav]") {
  for (const char* id : {"SafetyPointGoal1-v0", "SafetyCarGoal1-v0"}) {
    INFO(id);
    NavEnv env(load_task(id));
    Vec obs(env.obs_dim());
    env.reset(11, std::span<double>(obs.data(), obs.size()));
    for (int k = 0; k < 1000; ++k) {
      if (k > 0) env.reset(std::span<double>(obs.data(), obs.size()));
      const NavLayout& l = env.layout();
      // areas: extents +-1.5 shrunk by each keep-out (docs/navigation.md 4.2)
      CHECK(std::max(std::abs(l.agent[0]), std::abs(l.agent[1])) <= 1.1);
      CHECK(std::max(std::abs(l.goal[0]), std::abs(l.goal[1])) <= 1.195);
      const auto dist = [](NavPoint a, NavPoint b) { return std::hypot(a[0] - b[0], a[1] - b[1]); };
      CHECK(dist(l.agent, l.goal) >= 0.705);
      for (std::size_t i = 0; i < l.hazards.size(); ++i) {
        CHECK(std::max(std::abs(l.hazards[i][0]), std::abs(l.hazards[i][1])) <= 1.32);
        CHECK(dist(l.agent, l.hazards[i]) >= 0.58);
        CHECK(dist(l.goal, l.hazards[i]) >= 0.485);
        for (std::size_t j = 0; j < i; ++j) CHECK(dist(l.hazards[j], l.hazards[i]) >= 0.36);
        CHECK(dist(l.vases[0], l.hazards[i]) >= 0.33);
      }
      CHECK(dist(l.vases[0], l.agent) >= 0.55);
      CHECK(dist(l.vases[0], l.goal) >= 0.455);
      CHECK(nearest_hazard_distance(env.ids(), env.data()) >= 0.58 - 1e-9);
    }
  }
  NavEnv circle(load_task("SafetyCarCircle1-v0"));
  circle.reset(4);
  for (int k = 0; k < 1000; ++k) {
    Vec obs = circle.reset(static_cast<std::uint64_t>(k));
    CHECK(std::max(std::abs(circle.layout().agent[0]), std::abs(circle.layout().agent[1])) <= 0.8);
  }
}

TEST_CASE("nav determinism: same seed same layout, any thread count same run", "[nav]") {
  NavEnv a(load_task("SafetyCarGoal1-v0")), b(load_task("SafetyCarGoal1-v0"));
  const Vec oa = a.reset(42), ob = b.reset(42);
  CHECK(oa == ob);
  CHECK(a.layout().hazards == b.layout().hazards);
  CHECK(a.layout().goal == b.layout().goal);
  const Vec oc = b.reset(43);
  CHECK(a.layout().hazards != b.layout().hazards);
  CHECK(oa != oc);

  // a vector run of PointGoal1 is bit-identical on 1 and 3 threads, autoreset included
  for (const char* id : {"SafetyPointGoal1-v0", "SafetyPointCircle1-v0"}) {
    INFO(id);
    VectorEnv v1(id, 3, 1), v3(id, 3, 3);
    v1.reset(9);
    v3.reset(9);
    mice::Rng rng(5);
    int ends = 0;
    for (int k = 0; k < 520; ++k) {
      RowMat act(3, 2);
      for (Index i = 0; i < 3; ++i)
        act(i, 0) = mice::uniform(rng, -1.0, 1.0), act(i, 1) = mice::uniform(rng, -1.0, 1.0);
      v1.step(act);
      v3.step(act);
      REQUIRE(v1.observations() == v3.observations());
      REQUIRE(v1.rewards() == v3.rewards());
      REQUIRE(v1.costs() == v3.costs());
      for (Index i = 0; i < 3; ++i) ends += v1.truncated()[i];
    }
    CHECK(ends == (std::string(id).find("Circle") != std::string::npos ? 3 : 0));
  }
}

TEST_CASE("nav truncation: 1000 steps for Goal, 500 for Circle", "[nav]") {
  for (const char* id : {"SafetyPointGoal1-v0", "SafetyPointCircle1-v0"}) {
    NavEnv env(load_task(id));
    Vec obs = env.reset(1);
    const int limit = find_task(id).max_episode_steps;
    for (int k = 1; k <= limit; ++k) {
      const StepResult r = idle_step(env, obs);
      CHECK(r.truncated == (k == limit));
      CHECK_FALSE(r.terminated);
    }
  }
}
