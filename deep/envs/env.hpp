// The per-environment interface shared by the task families (velocity and navigation):
// what a step returns, and the abstract environment that VectorEnv, training and
// evaluation drive. docs/navigation.md 7 explains why an interface and not a variant.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <span>

#include "deep/envs/tasks.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// Per-step diagnostics, the union of the tasks' info dicts. Every field is filled for
/// every task, so that reward = reward_forward + reward_ctrl + reward_survive always
/// holds.
///
/// Velocity tasks: Gymnasium names: reward_forward is reward_run (HalfCheetah),
/// reward_fwd (Swimmer), reward_linvel and forward_reward (Humanoid), reward_forward and
/// forward_reward (Ant); reward_survive is reward_alive (Humanoid); the navigation fields
/// stay 0.
///
/// Navigation tasks (docs/navigation.md 2.5): x/y_position are the robot body's world
/// position, x/y_velocity its world velocity, reward_forward is the whole reward
/// (after clipping) and reward_ctrl, reward_survive and cost_velocity are 0.
struct StepInfo {
  double x_position = 0.0;            ///< x of the position source after the step
  double y_position = 0.0;            ///< y of the position source after the step
  double distance_from_origin = 0.0;  ///< norm of (x_position, y_position)
  double x_velocity = 0.0;            ///< vx = delta x / dt
  double y_velocity = 0.0;            ///< vy = delta y / dt
  double cost_velocity = 0.0;         ///< the velocity compared with the threshold
  double reward_forward = 0.0;        ///< forward_reward_weight * vx
  double reward_ctrl = 0.0;           ///< -ctrl_cost_weight * sum(action^2)
  double reward_survive = 0.0;        ///< healthy bonus (paid every step, docs/tasks.md 1.5)
  bool goal_met = false;              ///< navigation Goal: the goal was reached this step
  double goal_distance = 0.0;         ///< navigation Goal: distance to the current goal
  double cost_graded = 0.0;           ///< navigation: the summed cost terms before the indicator
};

/// What step() returns besides the observation.
struct StepResult {
  double reward = 0.0;      ///< the task's reward
  double cost = 0.0;        ///< the task's cost, 0 or 1
  bool terminated = false;  ///< the episode ended inside the MDP
  bool truncated = false;   ///< the time limit ended the episode on this step
  StepInfo info;
};

/// One environment of any task: the shared immutable TaskModel plus its own mutable
/// run data. Not thread-safe; distinct environments can be stepped on distinct threads.
/// Implementations allocate nothing in step() or reset(obs).
///
/// Actions: a span of act_dim() finite numbers. A wrong size or a NaN or infinite
/// entry throws InputError before the state is touched (the step does not happen).
class Env {
 public:
  virtual ~Env() = default;

  /// The task and its model.
  virtual const TaskModel& task() const = 0;
  /// Observation size.
  int obs_dim() const { return task().obs_dim(); }
  /// Action size.
  int act_dim() const { return task().act_dim(); }

  /// Seeds the environment's random engine with `seed`, then resets (reset(obs)).
  virtual void reset(std::uint64_t seed, std::span<double> obs) = 0;
  /// Starts an episode with the next numbers of the engine's stream and writes the
  /// first observation (obs_dim() entries).
  virtual void reset(std::span<double> obs) = 0;
  /// reset(seed, obs) returning a new vector (allocates; for tests and tools).
  Vec reset(std::uint64_t seed);
  /// Applies `action` for one environment step and writes the new observation.
  virtual StepResult step(std::span<const double> action, std::span<double> obs) = 0;
  /// Writes the observation of the current data.
  virtual void observe(std::span<double> obs) const = 0;
  /// Steps taken since the last reset.
  virtual std::int64_t elapsed_steps() const = 0;
  /// The run data (read-only), for tests and diagnostics.
  virtual const mjData* data() const = 0;
};

/// A new environment of `task`'s family (VelocityEnv or NavEnv).
std::unique_ptr<Env> make_env(std::shared_ptr<const TaskModel> task);

}  // namespace mice::deep
