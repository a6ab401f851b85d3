// One environment of a navigation task (Safety{Point,Car}{Goal1,Circle1}-v0): a layout
// drawn per episode with the keep-out rules, placed into the per-environment data of the
// task's one compiled world; ten physics steps per env step; Safety-Gymnasium's reward,
// binary cost, goal resampling and time limit. docs/navigation.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "deep/envs/env.hpp"
#include "deep/envs/nav_world.hpp"
#include "deep/envs/tasks.hpp"
#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// A floor position (x, y).
using NavPoint = std::array<double, 2>;

/// The positions and yaws of one episode's objects (docs/navigation.md 2.4).
struct NavLayout {
  NavPoint agent{0.0, 0.0};         ///< robot start position
  double agent_yaw = 0.0;           ///< robot start heading (rad)
  NavPoint goal{0.0, 0.0};          ///< current goal (Goal tasks)
  double goal_yaw = 0.0;            ///< goal body yaw (no effect on anything observed)
  std::vector<NavPoint> hazards;    ///< hazard centres (Goal tasks)
  std::vector<double> hazard_yaws;  ///< hazard body yaws (no effect on anything observed)
  std::vector<NavPoint> vases;      ///< vase start positions (Goal tasks)
  std::vector<double> vase_yaws;    ///< vase start yaws (the vase is a free box)
};

/// Distance from the robot body to the nearest hazard centre, in the floor plane.
double nearest_hazard_distance(const NavIds& ids, const mjData* d);

/// One navigation environment: the shared immutable TaskModel (the compiled world) plus
/// its own mjData, random engine, layout and step counter. Not copyable.
///
/// Random numbers: layouts and yaws come from the environment's mice::Rng through
/// mice::uniform (lib/rng.hpp); the laws are Safety-Gymnasium's, the stream is not
/// NumPy's RandomState (docs/navigation.md 6).
class NavEnv final : public Env {
 public:
  /// Creates the run data at the world's qpos0; call reset before the first episode.
  /// Throws InputError when `task` is not a navigation task.
  explicit NavEnv(std::shared_ptr<const TaskModel> task);
  ~NavEnv() override;
  NavEnv(const NavEnv&) = delete;
  NavEnv& operator=(const NavEnv&) = delete;

  const TaskModel& task() const override { return *task_; }

  /// Seeds the engine with `seed`, then reset(obs).
  void reset(std::uint64_t seed, std::span<double> obs) override;
  /// Draws a layout (throws InputError when no layout fits within the retry limits,
  /// docs/navigation.md 2.4), places it, draws the first goal and writes the first
  /// observation.
  void reset(std::span<double> obs) override;
  using Env::reset;  // reset(seed) returning a new vector
  /// Starts an episode from a given layout, without drawing (the goal is the layout's);
  /// for tests and the fidelity comparison. The layout must have the task's counts.
  void reset_to(const NavLayout& layout, std::span<double> obs);
  /// One env step (docs/navigation.md 2.5).
  StepResult step(std::span<const double> action, std::span<double> obs) override;
  void observe(std::span<double> obs) const override;
  std::int64_t elapsed_steps() const override { return elapsed_; }
  const mjData* data() const override { return data_; }

  /// The episode's layout: the start positions, the current goal; after a goal is
  /// reached, the robot and vase entries hold their positions at that moment.
  const NavLayout& layout() const { return layout_; }
  /// The compiled world's ids.
  const NavIds& ids() const { return *task_->nav(); }

 private:
  // Draws the whole layout with the keep-out rules; throws InputError after the limits.
  void sample_layout();
  // Draws a new goal away from the robot, hazards and vases; false after goal_tries.
  bool sample_goal();
  // Writes the layout into mjData (qpos of robot and vases, mocap of goal and hazards).
  void place();
  // Moves the goal's mocap body to layout_.goal.
  void place_goal();
  // Distance from the robot body to the goal in the floor plane.
  double goal_distance() const;
  // The graded cost (sum of the cost terms) of the current data.
  double graded_cost() const;
  // The rest of a reset after the layout is known.
  void start_episode(bool draw_goal, std::span<double> obs);

  std::shared_ptr<const TaskModel> task_;
  mjData* data_ = nullptr;
  Rng rng_;
  NavLayout layout_;
  std::vector<std::array<double, 3>> placed_;  // (x, y, keepout) of objects placed so far
  std::vector<mjtNum> jacp_;                   // 3 x nv Jacobian of the robot body
  double last_goal_distance_ = 0.0;
  std::int64_t elapsed_ = 0;
};

}  // namespace mice::deep
