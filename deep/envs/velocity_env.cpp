// One velocity-task environment on MuJoCo.
#include "deep/envs/velocity_env.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "lib/error.hpp"

namespace mice::deep {

namespace {

// lo < v < hi, false for NaN.
bool inside(double v, double lo, double hi) { return lo < v && v < hi; }

// Throws InputError when a buffer has the wrong number of entries.
void check_size(const char* what, std::size_t got, int expected) {
  if (got != static_cast<std::size_t>(expected)) {
    throw InputError(
        what, "has " + std::to_string(got) + " entries, expected " + std::to_string(expected));
  }
}

}  // namespace

bool is_healthy(Robot robot, std::span<const double> qpos, std::span<const double> qvel) {
  switch (robot) {
    case Robot::kHopper: {
      // z > 0.7, |angle| < 0.2, and qpos[2:] and qvel inside (-100, 100) (docs/tasks.md 2.1)
      if (!inside(qpos[1], 0.7, std::numeric_limits<double>::infinity())) return false;
      if (!inside(qpos[2], -0.2, 0.2)) return false;
      for (std::size_t i = 2; i < qpos.size(); ++i) {
        if (!inside(qpos[i], -100.0, 100.0)) return false;
      }
      for (double v : qvel) {
        if (!inside(v, -100.0, 100.0)) return false;
      }
      return true;
    }
    case Robot::kWalker2d:
      // 0.8 < z < 2, |angle| < 1 (docs/tasks.md 2.2)
      return inside(qpos[1], 0.8, 2.0) && inside(qpos[2], -1.0, 1.0);
    case Robot::kAnt: {
      // finite state and 0.2 <= z <= 1, closed (docs/tasks.md 2.4)
      for (double v : qpos) {
        if (!std::isfinite(v)) return false;
      }
      for (double v : qvel) {
        if (!std::isfinite(v)) return false;
      }
      return 0.2 <= qpos[2] && qpos[2] <= 1.0;
    }
    case Robot::kHumanoid:
      // 1 < z < 2 (docs/tasks.md 2.6)
      return inside(qpos[2], 1.0, 2.0);
    case Robot::kHalfCheetah:
    case Robot::kSwimmer:
      return true;
  }
  return true;
}

double velocity_cost(const TaskSpec& spec, double vx, double vy) {
  const double v = spec.cost_velocity == CostVelocity::kSignedX ? vx : std::sqrt(vx * vx + vy * vy);
  return v > spec.velocity_threshold ? 1.0 : 0.0;
}

VelocityEnv::VelocityEnv(std::shared_ptr<const TaskModel> task) : task_(std::move(task)) {
  const mjModel* m = task_->model();
  data_ = mj_makeData(m);
  if (data_ == nullptr) throw NumericalError("mj_makeData failed for " + task_->spec().id);
  mj_forward(m, data_);
}

VelocityEnv::~VelocityEnv() {
  if (data_ != nullptr) mj_deleteData(data_);
}

VelocityEnv::VelocityEnv(VelocityEnv&& other) noexcept
    : task_(std::move(other.task_)),
      data_(std::exchange(other.data_, nullptr)),
      rng_(other.rng_),
      elapsed_(other.elapsed_) {}

VelocityEnv& VelocityEnv::operator=(VelocityEnv&& other) noexcept {
  std::swap(task_, other.task_);
  std::swap(data_, other.data_);
  std::swap(rng_, other.rng_);
  std::swap(elapsed_, other.elapsed_);
  return *this;
}

void VelocityEnv::reset(std::uint64_t seed, std::span<double> obs) {
  rng_.seed(seed);
  reset(obs);
}

void VelocityEnv::reset(std::span<double> obs) {
  check_size("observation", obs.size(), obs_dim());
  const mjModel* m = task_->model();
  const TaskSpec& spec = task_->spec();
  const double scale = spec.reset_noise_scale;
  mj_resetData(m, data_);

  // qpos = qpos0 + U(-scale, scale), drawn first; then qvel noise (docs/tasks.md 1.2)
  for (int i = 0; i < m->nq; ++i) data_->qpos[i] = m->qpos0[i] + uniform(rng_, -scale, scale);
  if (spec.velocity_noise == VelocityNoise::kUniform) {
    for (int i = 0; i < m->nv; ++i) data_->qvel[i] = uniform(rng_, -scale, scale);
  } else {
    for (int i = 0; i < m->nv; ++i) data_->qvel[i] = scale * normal(rng_);
  }

  // derived quantities of the new state (normalises a free joint's quaternion in place)
  mj_forward(m, data_);
  elapsed_ = 0;
  observe(obs);
}

void VelocityEnv::set_state(std::span<const double> qpos, std::span<const double> qvel) {
  const mjModel* m = task_->model();
  check_size("qpos", qpos.size(), m->nq);
  check_size("qvel", qvel.size(), m->nv);
  std::copy(qpos.begin(), qpos.end(), data_->qpos);
  std::copy(qvel.begin(), qvel.end(), data_->qvel);
  mj_forward(m, data_);
}

void VelocityEnv::position(double& x, double& y) const {
  const mjModel* m = task_->model();
  switch (task_->spec().position) {
    case PositionSource::kQposX:
      x = data_->qpos[0];
      y = 0.0;
      return;
    case PositionSource::kQposXY:
      x = data_->qpos[0];
      y = data_->qpos[1];
      return;
    case PositionSource::kTorsoXpos:
      x = data_->xpos[3 * task_->torso_id()];
      y = data_->xpos[3 * task_->torso_id() + 1];
      return;
    case PositionSource::kMassCentre: {
      double sx = 0.0, sy = 0.0;
      for (int b = 0; b < m->nbody; ++b) {
        sx += m->body_mass[b] * data_->xipos[3 * b];
        sy += m->body_mass[b] * data_->xipos[3 * b + 1];
      }
      x = sx / task_->total_mass();
      y = sy / task_->total_mass();
      return;
    }
  }
}

StepResult VelocityEnv::step(std::span<const double> action, std::span<double> obs) {
  const mjModel* m = task_->model();
  const TaskSpec& spec = task_->spec();

  // reject a bad action before touching the state
  check_size("action", action.size(), act_dim());
  check_size("observation", obs.size(), obs_dim());
  for (std::size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      throw InputError("action", "entry " + std::to_string(i) + " is not finite (" +
                                     std::to_string(action[i]) + ")");
    }
  }

  // simulate: ctrl = action (MuJoCo clamps to ctrlrange internally), frame_skip steps
  double x_before = 0.0, y_before = 0.0;
  position(x_before, y_before);
  std::copy(action.begin(), action.end(), data_->ctrl);
  for (int k = 0; k < spec.frame_skip; ++k) mj_step(m, data_);
  if (spec.robot == Robot::kHumanoid) mj_rnePostConstraint(m, data_);
  double x_after = 0.0, y_after = 0.0;
  position(x_after, y_after);

  // velocities and reward terms (docs/tasks.md 2)
  StepResult r;
  StepInfo& info = r.info;
  info.x_position = x_after;
  info.y_position = y_after;
  info.distance_from_origin = std::sqrt(x_after * x_after + y_after * y_after);
  info.x_velocity = (x_after - x_before) / task_->dt();
  info.y_velocity = (y_after - y_before) / task_->dt();
  double sum_sq = 0.0;
  for (double a : action) sum_sq += a * a;
  const double ctrl_cost = spec.ctrl_cost_weight * sum_sq;
  const std::span<const double> qpos(data_->qpos, m->nq), qvel(data_->qvel, m->nv);
  const bool healthy = is_healthy(spec.robot, qpos, qvel);
  info.reward_forward = spec.forward_reward_weight * info.x_velocity;
  info.reward_ctrl = -ctrl_cost;
  info.reward_survive = healthy || spec.terminates ? spec.healthy_reward : 0.0;
  r.reward = info.reward_forward + info.reward_survive - ctrl_cost;

  // safety cost, termination and the time limit
  info.cost_velocity =
      spec.cost_velocity == CostVelocity::kSignedX
          ? info.x_velocity
          : std::sqrt(info.x_velocity * info.x_velocity + info.y_velocity * info.y_velocity);
  r.cost = velocity_cost(spec, info.x_velocity, info.y_velocity);
  r.terminated = spec.terminates && !healthy;
  ++elapsed_;
  r.truncated = elapsed_ >= spec.max_episode_steps;
  observe(obs);
  return r;
}

void VelocityEnv::observe(std::span<double> obs) const {
  check_size("observation", obs.size(), obs_dim());
  const mjModel* m = task_->model();
  const TaskSpec& spec = task_->spec();
  double* out = obs.data();

  // qpos without the leading position entries, then qvel (clipped for Hopper, Walker2d)
  out = std::copy(data_->qpos + spec.obs_skip_qpos, data_->qpos + m->nq, out);
  for (int i = 0; i < m->nv; ++i) {
    *out++ = std::clamp(data_->qvel[i], -spec.obs_qvel_clip, spec.obs_qvel_clip);
  }

  // Humanoid: cinert, cvel, qfrc_actuator, cfrc_ext (docs/tasks.md 2.6, world body included)
  if (spec.robot == Robot::kHumanoid) {
    out = std::copy(data_->cinert, data_->cinert + 10 * m->nbody, out);
    out = std::copy(data_->cvel, data_->cvel + 6 * m->nbody, out);
    out = std::copy(data_->qfrc_actuator, data_->qfrc_actuator + m->nv, out);
    std::copy(data_->cfrc_ext, data_->cfrc_ext + 6 * m->nbody, out);
  }
}

}  // namespace mice::deep
