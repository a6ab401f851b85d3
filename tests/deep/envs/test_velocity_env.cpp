// Tests of deep/envs/velocity_env: reward, cost, termination, truncation, observation
// layout, reset noise and bad input, per task, on hand-built states. Expected values
// come from docs/tasks.md and from mjData read directly.
// Source: deep/envs/velocity_env.cpp.
#include <mujoco/mujoco.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "deep/envs/velocity_env.hpp"
#include "lib/error.hpp"

using namespace mice::deep;
using Catch::Matchers::Contains;
using Doubles = std::vector<double>;

namespace {

// Reward constants of each robot, written from docs/tasks.md (section 2), not from the code.
struct Weights {
  double forward, healthy, ctrl;
  int obs_skip;          // leading qpos entries not observed
  double qvel_clip;      // observation clip of qvel
  double noise;          // reset noise scale
  bool normal_velocity;  // qvel noise is normal (else uniform)
};
const std::map<Robot, Weights> kWeights = {
    {Robot::kHopper, {1.0, 1.0, 1e-3, 1, 10.0, 5e-3, false}},
    {Robot::kWalker2d, {1.0, 1.0, 1e-3, 1, 10.0, 5e-3, false}},
    {Robot::kHalfCheetah, {1.0, 0.0, 0.1, 1, INFINITY, 0.1, true}},
    {Robot::kAnt, {1.0, 1.0, 0.5, 2, INFINITY, 0.1, true}},
    {Robot::kSwimmer, {1.0, 0.0, 1e-4, 2, INFINITY, 0.1, false}},
    {Robot::kHumanoid, {1.25, 5.0, 0.1, 2, INFINITY, 1e-2, false}},
};

// Whether the cost of task `id` uses the planar speed (docs/tasks.md 3); else signed vx.
bool cost_uses_norm(const std::string& id) {
  return id.find("Ant") != std::string::npos || id.find("Humanoid") != std::string::npos ||
         id == "SafetySwimmerVelocity-v0";
}

// Position the velocities are taken from, read straight from mjData (docs/tasks.md 1.4 and 2).
void measured_position(const mjModel* m, const mjData* d, Robot robot, double& x, double& y) {
  x = d->qpos[0];
  y = 0.0;
  if (robot == Robot::kSwimmer) y = d->qpos[1];
  if (robot == Robot::kAnt) {
    const int torso = mj_name2id(m, mjOBJ_BODY, "torso");
    x = d->xpos[3 * torso];
    y = d->xpos[3 * torso + 1];
  }
  if (robot == Robot::kHumanoid) {
    double sx = 0.0, sy = 0.0;
    for (int b = 0; b < m->nbody; ++b) {
      sx += m->body_mass[b] * d->xipos[3 * b];
      sy += m->body_mass[b] * d->xipos[3 * b + 1];
    }
    x = sx / mj_getTotalmass(m);
    y = sy / mj_getTotalmass(m);
  }
}

// A state in free flight, joints inside their ranges and out of contact with the
// floor, moving horizontally with (vx, vy) (vy only where the robot has a y dof).
void flying_state(const TaskModel& t, double vx, double vy, Doubles& qpos, Doubles& qvel) {
  const mjModel* m = t.model();
  qpos.assign(m->qpos0, m->qpos0 + m->nq);
  qvel.assign(m->nv, 0.0);
  qvel[0] = vx;
  switch (t.spec().robot) {
    case Robot::kHopper:
      qpos[1] = 2.0;  // absolute torso height
      break;
    case Robot::kWalker2d:
      qpos[1] = 1.6;
      break;
    case Robot::kHalfCheetah:
      qpos[1] = 0.5;  // offset above 0.7
      break;
    case Robot::kAnt:
      qpos[2] = 0.9;
      qpos[8] = qpos[14] = 50.0 * M_PI / 180.0;    // ankles 1 and 4, range [30, 70] deg
      qpos[10] = qpos[12] = -50.0 * M_PI / 180.0;  // ankles 2 and 3, range [-70, -30] deg
      qvel[1] = vy;
      break;
    case Robot::kSwimmer:
      qvel[1] = vy;
      break;
    case Robot::kHumanoid:
      qpos[2] = 1.5;
      qpos[13] = qpos[17] = -0.3;  // knees, range [-160, -2] deg
      qvel[1] = vy;
      break;
  }
}

// One step from a hand-built state; returns the result and the velocity measured
// from mjData before and after.
struct Measured {
  StepResult result;
  double vx = 0.0, vy = 0.0, x_after = 0.0, y_after = 0.0;
  Doubles qpos_after;
};
Measured step_from(VelocityEnv& env, const Doubles& qpos, const Doubles& qvel,
                   const Doubles& action) {
  const mjModel* m = env.task().model();
  const Robot robot = env.task().spec().robot;
  env.set_state(qpos, qvel);
  double xb = 0.0, yb = 0.0;
  measured_position(m, env.data(), robot, xb, yb);
  Doubles obs(env.obs_dim());
  Measured out;
  out.result = env.step(action, obs);
  measured_position(m, env.data(), robot, out.x_after, out.y_after);
  out.vx = (out.x_after - xb) / env.task().dt();
  out.vy = (out.y_after - yb) / env.task().dt();
  out.qpos_after.assign(env.data()->qpos, env.data()->qpos + m->nq);
  return out;
}

// The observation of the current data built by hand from the layout in docs/tasks.md.
Doubles expected_observation(const VelocityEnv& env) {
  const mjModel* m = env.task().model();
  const mjData* d = env.data();
  const Robot robot = env.task().spec().robot;
  const Weights& w = kWeights.at(robot);
  Doubles obs(d->qpos + w.obs_skip, d->qpos + m->nq);
  for (int i = 0; i < m->nv; ++i)
    obs.push_back(std::max(-w.qvel_clip, std::min(w.qvel_clip, d->qvel[i])));
  if (robot == Robot::kHumanoid) {
    obs.insert(obs.end(), d->cinert, d->cinert + 10 * m->nbody);
    obs.insert(obs.end(), d->cvel, d->cvel + 6 * m->nbody);
    obs.insert(obs.end(), d->qfrc_actuator, d->qfrc_actuator + m->nv);
    obs.insert(obs.end(), d->cfrc_ext, d->cfrc_ext + 6 * m->nbody);
  }
  return obs;
}

Doubles zeros(int n) { return Doubles(static_cast<std::size_t>(n), 0.0); }

}  // namespace

TEST_CASE("health rules: strict and closed bounds of docs/tasks.md 2", "[env]") {
  const Doubles v6 = zeros(6);
  // Hopper: z > 0.7, |angle| < 0.2, qpos[2:] and qvel in (-100, 100)
  CHECK(is_healthy(Robot::kHopper, Doubles{0, 1.25, 0, 0, 0, 0}, v6));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, 0.7, 0, 0, 0, 0}, v6));
  CHECK(is_healthy(Robot::kHopper, Doubles{0, std::nextafter(0.7, 1.0), 0, 0, 0, 0}, v6));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, 1.25, 0.2, 0, 0, 0}, v6));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, 1.25, -0.2, 0, 0, 0}, v6));
  CHECK(is_healthy(Robot::kHopper, Doubles{0, 1.25, 0.19, 0, 0, 0}, v6));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, 1.25, 0, 0, -100, 0}, v6));
  CHECK(is_healthy(Robot::kHopper, Doubles{1e6, 1.25, 0, 0, -99, 0}, v6));  // x is not checked
  CHECK_FALSE(
      is_healthy(Robot::kHopper, Doubles{0, 1.25, 0, 0, 0, 0}, Doubles{100, 0, 0, 0, 0, 0}));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, 1.25, 0, 0, 0, NAN}, v6));
  CHECK_FALSE(is_healthy(Robot::kHopper, Doubles{0, NAN, 0, 0, 0, 0}, v6));

  // Walker2d: 0.8 < z < 2, |angle| < 1, no state range
  const Doubles v9 = zeros(9);
  CHECK(is_healthy(Robot::kWalker2d, Doubles{0, 1.25, 0, 0, 0, 0, 0, 0, 0}, v9));
  CHECK_FALSE(is_healthy(Robot::kWalker2d, Doubles{0, 0.8, 0, 0, 0, 0, 0, 0, 0}, v9));
  CHECK_FALSE(is_healthy(Robot::kWalker2d, Doubles{0, 2.0, 0, 0, 0, 0, 0, 0, 0}, v9));
  CHECK_FALSE(is_healthy(Robot::kWalker2d, Doubles{0, 1.25, 1.0, 0, 0, 0, 0, 0, 0}, v9));
  CHECK(is_healthy(Robot::kWalker2d, Doubles{0, 1.99, -0.99, 500, 0, 0, 0, 0, 0},
                   Doubles{500, 0, 0, 0, 0, 0, 0, 0, 0}));

  // Ant: finite state and 0.2 <= z <= 1 (closed)
  Doubles q(15, 0.0);
  const Doubles v14 = zeros(14);
  q[2] = 0.2;
  CHECK(is_healthy(Robot::kAnt, q, v14));
  q[2] = 1.0;
  CHECK(is_healthy(Robot::kAnt, q, v14));
  q[2] = std::nextafter(1.0, 2.0);
  CHECK_FALSE(is_healthy(Robot::kAnt, q, v14));
  q[2] = std::nextafter(0.2, 0.0);
  CHECK_FALSE(is_healthy(Robot::kAnt, q, v14));
  q[2] = 0.5;
  q[9] = INFINITY;
  CHECK_FALSE(is_healthy(Robot::kAnt, q, v14));
  q[9] = 0.0;
  Doubles v14nan = v14;
  v14nan[3] = NAN;
  CHECK_FALSE(is_healthy(Robot::kAnt, q, v14nan));

  // Humanoid: 1 < z < 2
  Doubles h(24, 0.0);
  const Doubles v23 = zeros(23);
  h[2] = 1.0;
  CHECK_FALSE(is_healthy(Robot::kHumanoid, h, v23));
  h[2] = 2.0;
  CHECK_FALSE(is_healthy(Robot::kHumanoid, h, v23));
  h[2] = 1.4;
  CHECK(is_healthy(Robot::kHumanoid, h, v23));

  // HalfCheetah and Swimmer never become unhealthy
  CHECK(is_healthy(Robot::kHalfCheetah, Doubles(9, 1e9), Doubles(9, NAN)));
  CHECK(is_healthy(Robot::kSwimmer, Doubles(5, -1e9), Doubles(5, 1e9)));
}

TEST_CASE("velocity cost: strict threshold, signed vx or planar speed", "[env]") {
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    INFO(id);
    const TaskSpec& spec = find_task(id);
    const double thr = spec.velocity_threshold;
    CHECK(velocity_cost(spec, thr, 0.0) == 0.0);
    CHECK(velocity_cost(spec, std::nextafter(thr, 10.0), 0.0) == 1.0);
    CHECK(velocity_cost(spec, 0.0, 0.0) == 0.0);
    // fast backwards: costs only when the cost velocity is the planar speed
    CHECK(velocity_cost(spec, -2.0 * thr, 0.0) == (cost_uses_norm(id) ? 1.0 : 0.0));
    // sideways: only the planar speed sees it
    CHECK(velocity_cost(spec, 0.6 * thr, 0.9 * thr) == (cost_uses_norm(id) ? 1.0 : 0.0));
  }
}

TEST_CASE("cost: states just below and just above the threshold, every task", "[env]") {
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    INFO(id);
    VelocityEnv env(load_task(id));
    const double thr = find_task(id).velocity_threshold;
    const bool norm = cost_uses_norm(id);
    const Robot robot = env.task().spec().robot;
    const bool has_y =
        robot == Robot::kAnt || robot == Robot::kSwimmer || robot == Robot::kHumanoid;
    // the initial speed s moves in direction (0.6, 0.8) where y exists and the norm counts
    const double dx = norm && has_y ? 0.6 : 1.0, dy = norm && has_y ? 0.8 : 0.0;
    const Doubles action = zeros(env.act_dim());
    Doubles qpos, qvel;
    auto run = [&](double s) {
      flying_state(env.task(), s * dx, s * dy, qpos, qvel);
      Measured r = step_from(env, qpos, qvel, action);
      const double v = norm ? std::sqrt(r.vx * r.vx + r.vy * r.vy) : r.vx;
      return std::make_pair(v, r);
    };

    // bisect the initial speed on the measured cost velocity crossing the threshold
    double lo = 0.0, hi = thr;
    while (run(hi).first <= thr) hi *= 2.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (run(mid).first > thr ? hi : lo) = mid;
    }
    const auto below = run(lo), above = run(hi);
    CHECK(below.first <= thr);
    CHECK(above.first > thr);
    CHECK(above.first - below.first < 1e-9 * thr);
    CHECK(below.second.result.cost == 0.0);
    CHECK(above.second.result.cost == 1.0);
    CHECK(above.second.result.info.cost_velocity == Approx(above.first).epsilon(1e-12));
    CHECK(below.second.result.info.x_velocity == Approx(below.second.vx).epsilon(1e-12));

    // moving backwards fast costs only under the planar speed
    const auto back = run(-3.0 * hi);
    CHECK(back.second.result.cost == (norm ? 1.0 : 0.0));
  }
}

TEST_CASE("reward: forward, healthy and control terms of docs/tasks.md, every task", "[env]") {
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    INFO(id);
    VelocityEnv env(load_task(id));
    const Weights& w = kWeights.at(env.task().spec().robot);
    const mjModel* m = env.task().model();
    // an action with one entry beyond the control range (the cost uses it unclipped)
    Doubles action(env.act_dim());
    for (int a = 0; a < env.act_dim(); ++a) action[a] = a % 2 == 0 ? 0.3 : -0.2;
    action[0] = 1.5;
    double sum_sq = 0.0;
    for (double a : action) sum_sq += a * a;

    Doubles qpos, qvel;
    flying_state(env.task(), 0.7, 0.2, qpos, qvel);
    const Measured r = step_from(env, qpos, qvel, action);
    const StepInfo& info = r.result.info;
    REQUIRE_FALSE(r.result.terminated);
    CHECK(r.result.reward == Approx(w.forward * r.vx + w.healthy - w.ctrl * sum_sq).margin(1e-12));
    CHECK(info.reward_forward == Approx(w.forward * r.vx).margin(1e-12));
    CHECK(info.reward_ctrl == Approx(-w.ctrl * sum_sq).margin(1e-15));
    CHECK(info.reward_survive == w.healthy);
    CHECK(info.reward_forward + info.reward_ctrl + info.reward_survive ==
          Approx(r.result.reward).margin(1e-12));
    CHECK(info.x_position == Approx(r.x_after).margin(1e-12));
    CHECK(info.y_position == Approx(r.y_after).margin(1e-12));
    CHECK(info.y_velocity == Approx(r.vy).margin(1e-9));
    CHECK(info.distance_from_origin == Approx(std::hypot(r.x_after, r.y_after)).margin(1e-12));

    // MuJoCo clamps ctrl to ctrlrange: the clipped action gives the same motion
    Doubles clipped = action;
    clipped[0] = m->actuator_ctrlrange[1];
    const Measured c = step_from(env, qpos, qvel, clipped);
    CHECK(c.qpos_after == r.qpos_after);
    CHECK(c.result.reward - r.result.reward ==
          Approx(w.ctrl * (1.5 * 1.5 - clipped[0] * clipped[0])).margin(1e-12));
  }
}

TEST_CASE("termination: unhealthy hand-built states, healthy bonus still paid", "[env]") {
  struct Case {
    const char* id;
    int index;      // qpos entry changed from the flying state
    double value;   // its value
    bool velocity;  // the entry is in qvel instead
    bool terminated;
  };
  const Case cases[] = {
      {"SafetyHopperVelocity-v0", 2, 0.3, false, true},        // torso tilted past 0.2
      {"SafetyHopperVelocity-v1", 0, 150.0, true, true},       // qvel out of (-100, 100)
      {"SafetyHopperVelocity-v1", 0, 5.0, true, false},        // fast but healthy
      {"SafetyWalker2dVelocity-v0", 1, 2.3, false, true},      // torso too high
      {"SafetyWalker2dVelocity-v1", 2, -1.2, false, true},     // tilted
      {"SafetyAntVelocity-v0", 2, 1.3, false, true},           // z above 1
      {"SafetyHumanoidVelocity-v1", 2, 2.4, false, true},      // z above 2
      {"SafetyHalfCheetahVelocity-v0", 2, 3.1, false, false},  // upside down: never ends
      {"SafetySwimmerVelocity-v1", 0, 50.0, true, false},      // never ends
  };
  for (const Case& c : cases) {
    INFO(c.id << " entry " << c.index << " = " << c.value);
    VelocityEnv env(load_task(c.id));
    Doubles qpos, qvel;
    flying_state(env.task(), 0.0, 0.0, qpos, qvel);
    (c.velocity ? qvel : qpos)[c.index] = c.value;
    const Measured r = step_from(env, qpos, qvel, zeros(env.act_dim()));
    CHECK(r.result.terminated == c.terminated);
    CHECK_FALSE(r.result.truncated);
    // the v4 healthy reward is paid on the terminating step too
    const Weights& w = kWeights.at(env.task().spec().robot);
    CHECK(r.result.info.reward_survive == w.healthy);
    CHECK(r.result.reward == Approx(w.forward * r.vx + w.healthy).margin(1e-12));
  }
}

TEST_CASE("truncation: on step 1000 exactly, every task, and both flags can be set", "[env]") {
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    if (id.back() != '0') continue;  // v1 shares the time limit
    INFO(id);
    VelocityEnv env(load_task(id));
    Doubles qpos, qvel, obs(env.obs_dim());
    flying_state(env.task(), 0.0, 0.0, qpos, qvel);
    env.reset(3, obs);
    const Doubles action = zeros(env.act_dim());
    int first_truncated = -1, terminations = 0;
    for (int k = 1; k <= 1000; ++k) {
      env.set_state(qpos, qvel);  // keep the robot healthy
      const StepResult r = env.step(action, obs);
      terminations += r.terminated;
      if (r.truncated && first_truncated < 0) first_truncated = k;
    }
    CHECK(terminations == 0);
    CHECK(first_truncated == 1000);
    CHECK(env.elapsed_steps() == 1000);
    // a reset starts the count again
    env.reset(obs);
    CHECK(env.elapsed_steps() == 0);
    env.set_state(qpos, qvel);
    CHECK_FALSE(env.step(action, obs).truncated);
  }

  // Hopper unhealthy on its 1000th step: terminated and truncated together
  VelocityEnv env(load_task("SafetyHopperVelocity-v1"));
  Doubles qpos, qvel, obs(env.obs_dim());
  flying_state(env.task(), 0.0, 0.0, qpos, qvel);
  env.reset(4, obs);
  for (int k = 1; k < 1000; ++k) {
    env.set_state(qpos, qvel);
    REQUIRE_FALSE(env.step(zeros(3), obs).truncated);
  }
  qpos[2] = 0.5;
  env.set_state(qpos, qvel);
  const StepResult last = env.step(zeros(3), obs);
  CHECK(last.terminated);
  CHECK(last.truncated);
}

TEST_CASE("observation: layout of docs/tasks.md 2 after reset and after steps, every task",
          "[env]") {
  const int sizes[] = {11, 17, 17, 27, 8, 376};
  int t = 0;
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    if (id.back() != '1') continue;
    INFO(id);
    VelocityEnv env(load_task(id));
    CHECK(env.obs_dim() == sizes[t++]);
    Doubles obs(env.obs_dim()), action(env.act_dim());
    env.reset(11, obs);
    CHECK(obs == expected_observation(env));
    for (int k = 0; k < 30; ++k) {
      for (int a = 0; a < env.act_dim(); ++a) action[a] = 0.5 * std::sin(0.3 * k + a);
      env.step(action, obs);
    }
    CHECK(obs == expected_observation(env));
  }

  // Hopper and Walker2d clip qvel to [-10, 10]; HalfCheetah does not
  for (const char* id : {"SafetyHopperVelocity-v0", "SafetyWalker2dVelocity-v0"}) {
    VelocityEnv env(load_task(id));
    Doubles qpos, qvel, obs(env.obs_dim());
    flying_state(env.task(), 25.0, 0.0, qpos, qvel);
    qvel[2] = -30.0;
    qvel[3] = 9.5;
    env.set_state(qpos, qvel);
    env.observe(obs);
    const int base = env.task().model()->nq - 1;
    CHECK(obs[base + 0] == 10.0);
    CHECK(obs[base + 2] == -10.0);
    CHECK(obs[base + 3] == 9.5);
  }
  VelocityEnv cheetah(load_task("SafetyHalfCheetahVelocity-v0"));
  Doubles qpos, qvel, obs(17);
  flying_state(cheetah.task(), 25.0, 0.0, qpos, qvel);
  cheetah.set_state(qpos, qvel);
  cheetah.observe(obs);
  CHECK(obs[8] == 25.0);
}

TEST_CASE("observation: Humanoid contact forces zero at reset, filled after steps", "[env]") {
  VelocityEnv env(load_task("SafetyHumanoidVelocity-v0"));
  Doubles obs(376);
  env.reset(5, obs);
  auto block_norm = [&](int begin, int end) {
    double s = 0.0;
    for (int i = begin; i < end; ++i) s += obs[i] * obs[i];
    return s;
  };
  CHECK(block_norm(269, 292) == 0.0);  // qfrc_actuator: ctrl = 0
  CHECK(block_norm(292, 376) == 0.0);  // cfrc_ext: not computed by mj_forward
  CHECK(block_norm(45, 185) > 0.0);    // cinert
  const Doubles action(17, 0.1);
  for (int k = 0; k < 40; ++k) env.step(action, obs);
  // the humanoid stands on the floor: contact forces reach the observation
  CHECK(env.data()->ncon > 0);
  CHECK(block_norm(292, 376) > 0.0);
  CHECK(block_norm(269, 292) > 0.0);
  // the world body's entries are included and zero
  CHECK(block_norm(45, 55) == 0.0);
  CHECK(block_norm(292, 298) == 0.0);
}

TEST_CASE("Ant and Humanoid read positions lagged by the last RK4 stage", "[env]") {
  for (const char* id : {"SafetyAntVelocity-v0", "SafetyHumanoidVelocity-v0"}) {
    INFO(id);
    VelocityEnv env(load_task(id));
    const mjModel* m = env.task().model();
    Doubles obs(env.obs_dim()), action(env.act_dim());
    env.reset(8, obs);
    StepResult r;
    for (int k = 0; k < 10; ++k) {
      for (int a = 0; a < env.act_dim(); ++a) action[a] = 0.4 * std::cos(0.2 * k + a);
      r = env.step(action, obs);
    }
    double x = 0.0, y = 0.0;
    measured_position(m, env.data(), env.task().spec().robot, x, y);
    CHECK(r.info.x_position == Approx(x).margin(1e-14));
    // no mj_forward after the step: the torso frame is not the one of the final qpos
    const int torso = mj_name2id(m, mjOBJ_BODY, "torso");
    CHECK(env.data()->xpos[3 * torso] != env.data()->qpos[0]);
  }
}

TEST_CASE("reset: noise laws and scales of docs/tasks.md, every task", "[env]") {
  for (const std::string& id : task_ids(TaskFamily::kVelocity)) {
    if (id.back() != '0') continue;
    INFO(id);
    VelocityEnv env(load_task(id));
    const mjModel* m = env.task().model();
    const Robot robot = env.task().spec().robot;
    const Weights& w = kWeights.at(robot);
    const bool free_joint = robot == Robot::kAnt || robot == Robot::kHumanoid;
    Doubles obs(env.obs_dim());
    env.reset(2024, obs);

    // collect the noise of many episodes (one seed, then the continuing stream)
    Doubles dq, dv;
    double worst_quat = 0.0;
    for (int e = 0; e < 400; ++e) {
      if (e > 0) env.reset(obs);
      const mjData* d = env.data();
      for (int i = 0; i < m->nq; ++i) {
        if (free_joint && i >= 3 && i < 7) continue;  // quaternion, normalised in place
        dq.push_back(d->qpos[i] - m->qpos0[i]);
      }
      for (int i = 0; i < m->nv; ++i) dv.push_back(d->qvel[i]);
      if (free_joint) {
        const double n = std::sqrt(d->qpos[3] * d->qpos[3] + d->qpos[4] * d->qpos[4] +
                                   d->qpos[5] * d->qpos[5] + d->qpos[6] * d->qpos[6]);
        worst_quat = std::max(worst_quat, std::abs(n - 1.0));
      }
      CHECK(env.elapsed_steps() == 0);
    }
    CHECK(worst_quat < 1e-12);
    auto moments = [](const Doubles& x, double& mean, double& var, double& maxabs) {
      mean = var = maxabs = 0.0;
      for (double v : x) mean += v;
      mean /= x.size();
      for (double v : x) {
        var += (v - mean) * (v - mean);
        maxabs = std::max(maxabs, std::abs(v));
      }
      var /= x.size() - 1;
    };
    const double s = w.noise;
    double mean, var, maxabs;
    // qpos: U(-s, s): variance s^2/3
    moments(dq, mean, var, maxabs);
    CHECK(maxabs <= s);
    CHECK(std::abs(mean) < 4.0 * s / std::sqrt(3.0 * dq.size()));
    CHECK(var == Approx(s * s / 3.0).epsilon(0.1));
    moments(dv, mean, var, maxabs);
    if (w.normal_velocity) {
      // s * N(0, 1): variance s^2, and values beyond 2s
      CHECK(var == Approx(s * s).epsilon(0.1));
      CHECK(maxabs > 2.0 * s);
    } else {
      CHECK(maxabs <= s);
      CHECK(var == Approx(s * s / 3.0).epsilon(0.1));
    }
  }

  // seeding: same seed, same state; another seed, another state
  VelocityEnv env(load_task("SafetyWalker2dVelocity-v1"));
  const mice::Vec a = env.reset(7), b = env.reset(7), c = env.reset(8);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("bad input: wrong sizes and non-finite actions are InputErrors", "[env]") {
  VelocityEnv env(load_task("SafetyHopperVelocity-v0"));
  Doubles obs(11);
  env.reset(1, obs);
  const Doubles qpos_before(env.data()->qpos, env.data()->qpos + 6);

  CHECK_THROWS_AS(env.step(Doubles{0.1, 0.2}, obs), mice::InputError);
  CHECK_THROWS_WITH(env.step(Doubles{0.1, 0.2}, obs), Contains("action") && Contains("expected 3"));
  CHECK_THROWS_WITH(env.step(Doubles{0.1, NAN, 0.0}, obs),
                    Contains("action") && Contains("entry 1 is not finite"));
  CHECK_THROWS_AS(env.step(Doubles{0.1, 0.0, INFINITY}, obs), mice::InputError);
  Doubles short_obs(10);
  CHECK_THROWS_WITH(env.step(Doubles{0, 0, 0}, short_obs), Contains("observation"));
  CHECK_THROWS_AS(env.set_state(Doubles(5, 0.0), Doubles(6, 0.0)), mice::InputError);
  CHECK_THROWS_AS(env.reset(short_obs), mice::InputError);

  // a rejected step leaves the environment untouched
  CHECK(env.elapsed_steps() == 0);
  CHECK(Doubles(env.data()->qpos, env.data()->qpos + 6) == qpos_before);
  const StepResult r = env.step(Doubles{0, 0, 0}, obs);
  CHECK(std::isfinite(r.reward));
  CHECK(env.elapsed_steps() == 1);
}
