// One environment of a velocity task: Gymnasium v4 dynamics, reward, termination and
// observation, plus Safety-Gymnasium's velocity cost and the 1000-step time limit.
//
// Step semantics (docs/tasks.md 1.3): ctrl = action (not clipped by the env; MuJoCo clamps it
// to ctrlrange internally), frame_skip calls of mj_step, then the derived quantities
// are read from mjData without another mj_forward, so Ant's torso xpos and
// Humanoid's xipos lag one RK4 stage, exactly as in Gymnasium v4. mj_rnePostConstraint
// runs after the substeps only for Humanoid, the one task that reads its outputs
// (cfrc_ext); for the others it would change nothing observable.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "deep/envs/env.hpp"
#include "deep/envs/tasks.hpp"
#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// Health rule of `robot` on a state (docs/tasks.md 2): strict bounds except Ant's closed z
/// range. HalfCheetah and Swimmer are always healthy.
bool is_healthy(Robot robot, std::span<const double> qpos, std::span<const double> qvel);

/// Safety cost of `spec` for velocities (vx, vy): 1 when the task's cost velocity is
/// strictly greater than the threshold, else 0 (docs/tasks.md 1.8).
double velocity_cost(const TaskSpec& spec, double vx, double vy);

/// One environment: the shared immutable TaskModel plus its own mutable run data
/// (mjData, random engine, step counter). Movable, not copyable. Not thread-safe;
/// distinct environments can be stepped on distinct threads. No heap allocation in
/// step() or reset().
///
/// Actions: a span of act_dim() finite numbers. A wrong size or a NaN or infinite
/// entry throws InputError before the state is touched (the step does not happen).
///
/// Random numbers: reset noise comes from the environment's mice::Rng through
/// mice::uniform / mice::normal (lib/rng.hpp), so the noise laws are those of
/// docs/tasks.md but the streams differ from NumPy's.
class VelocityEnv final : public Env {
 public:
  /// Creates the run data at the model's qpos0 with zero velocity (no noise); call
  /// reset before the first episode.
  explicit VelocityEnv(std::shared_ptr<const TaskModel> task);
  ~VelocityEnv() override;
  VelocityEnv(VelocityEnv&& other) noexcept;
  VelocityEnv& operator=(VelocityEnv&& other) noexcept;
  VelocityEnv(const VelocityEnv&) = delete;
  VelocityEnv& operator=(const VelocityEnv&) = delete;

  /// The task and its model.
  const TaskModel& task() const override { return *task_; }

  /// Seeds the random engine with `seed`, then resets (see reset(obs)).
  void reset(std::uint64_t seed, std::span<double> obs) override;
  /// Starts an episode with the next noise from the engine's stream: mj_resetData,
  /// qpos = qpos0 + noise, qvel = noise, mj_forward, step counter 0. Writes the
  /// observation to `obs` (obs_dim() entries).
  void reset(std::span<double> obs) override;
  using Env::reset;  // reset(seed) returning a new vector

  /// Applies `action` for one environment step and writes the new observation.
  StepResult step(std::span<const double> action, std::span<double> obs) override;

  /// Sets qpos (nq) and qvel (nv) and runs mj_forward, like Gymnasium's set_state.
  /// The step counter is unchanged. For tests and hand-built states.
  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  /// Writes the observation of the current data.
  void observe(std::span<double> obs) const override;

  /// Steps taken since the last reset.
  std::int64_t elapsed_steps() const override { return elapsed_; }
  /// The run data (read-only), for tests and diagnostics.
  const mjData* data() const override { return data_; }

 private:
  // Position (x, y) of the task's position source in the current data.
  void position(double& x, double& y) const;

  std::shared_ptr<const TaskModel> task_;
  mjData* data_ = nullptr;
  Rng rng_;
  std::int64_t elapsed_ = 0;
};

}  // namespace mice::deep
