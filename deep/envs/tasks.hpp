// The task registry: the six Safety-Gymnasium velocity tasks, -v0 and -v1, and the four
// navigation tasks Safety{Point,Car}{Goal1,Circle1}-v0; a registry of task descriptions
// and the compiled MuJoCo model of a task, loaded once and shared read-only by every
// environment that runs it.
// Source of every number: docs/tasks.md (sections 2 and 3) for the velocity tasks,
// docs/navigation.md for the navigation tasks.
#pragma once

#include <mujoco/mujoco.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "deep/envs/nav_spec.hpp"

namespace mice::deep {

/// The task family: which environment class runs the task.
enum class TaskFamily {
  kVelocity,    ///< VelocityEnv (docs/tasks.md)
  kNavigation,  ///< NavEnv (docs/navigation.md)
};

/// The simulated robot of a velocity task; selects the health rule and the observation extras.
enum class Robot { kHopper, kWalker2d, kHalfCheetah, kAnt, kSwimmer, kHumanoid };

/// Which position the velocities are differences of (docs/tasks.md 1.4).
enum class PositionSource {
  kQposX,       ///< (qpos[0], 0) after the step: the final state (Hopper, Walker2d, HalfCheetah)
  kQposXY,      ///< (qpos[0], qpos[1]) after the step (Swimmer)
  kTorsoXpos,   ///< the torso body frame position `xpos` (Ant; lags one RK4 stage)
  kMassCentre,  ///< the mass-weighted mean of `xipos` over all bodies (Humanoid; lags too)
};

/// Which velocity the safety cost compares with the threshold (docs/tasks.md 3).
enum class CostVelocity {
  kSignedX,     ///< vx, signed: moving backwards never costs
  kPlanarNorm,  ///< sqrt(vx^2 + vy^2)
};

/// Law of the reset noise added to qvel; qpos noise is always U(-scale, scale) (docs/tasks.md 2).
enum class VelocityNoise {
  kUniform,  ///< U(-scale, scale)
  kNormal,   ///< scale * N(0, 1)
};

/// Everything that defines one task version. The defaults describe no particular
/// task; the registry fills every field from the docs/tasks.md section named in tasks.cpp.
/// id, family, model_file, frame_skip and max_episode_steps apply to every family;
/// the fields from `robot` to `obs_qvel_clip` describe velocity tasks only, and `nav`
/// navigation tasks only.
struct TaskSpec {
  /// Registered id, e.g. "SafetyHopperVelocity-v1".
  std::string id;
  /// Which environment class runs the task.
  TaskFamily family = TaskFamily::kVelocity;
  /// Robot family (velocity tasks).
  Robot robot = Robot::kHopper;
  /// Model file name inside the asset folder.
  std::string model_file;
  /// MuJoCo steps per environment step; dt = timestep * frame_skip (docs/tasks.md 1.1).
  int frame_skip = 1;
  /// Weight of the forward velocity vx in the reward.
  double forward_reward_weight = 1.0;
  /// Weight of the control cost, sum of squared actions.
  double ctrl_cost_weight = 0.0;
  /// Healthy bonus per step (0 for tasks without one); paid on every step, the
  /// terminating one included (the v4 quirk, docs/tasks.md 1.5).
  double healthy_reward = 0.0;
  /// Whether an unhealthy state ends the episode (false for HalfCheetah and Swimmer).
  bool terminates = false;
  /// Half-width of the uniform qpos noise, and the qvel noise scale, at reset.
  double reset_noise_scale = 0.0;
  /// Law of the qvel reset noise.
  VelocityNoise velocity_noise = VelocityNoise::kUniform;
  /// Position the velocities are computed from.
  PositionSource position = PositionSource::kQposX;
  /// Velocity the safety cost uses.
  CostVelocity cost_velocity = CostVelocity::kSignedX;
  /// cost = 1 when the cost velocity is strictly above this (docs/tasks.md 3).
  double velocity_threshold = 0.0;
  /// Leading qpos entries left out of the observation (1: x; 2: x and y).
  int obs_skip_qpos = 1;
  /// qvel is clipped to [-clip, clip] in the observation (infinity: no clipping).
  double obs_qvel_clip = std::numeric_limits<double>::infinity();
  /// Episode length limit: truncated = true on this step (docs/tasks.md 1.6, SafeTimeLimit).
  int max_episode_steps = 1000;
  /// Navigation tasks: the whole description (docs/navigation.md).
  NavSpec nav;
};

/// All registered task ids, in a fixed order (six velocity tasks x two versions, then
/// SafetyPointGoal1-v0, SafetyCarGoal1-v0, SafetyPointCircle1-v0, SafetyCarCircle1-v0).
const std::vector<std::string>& task_ids();

/// The registered ids of one family, in registry order.
const std::vector<std::string>& task_ids(TaskFamily family);

/// The description of task `id`. Throws InputError naming the known tasks (or, for a
/// known task with an unknown version, the known versions; for a navigation task with
/// an unknown level, the known levels).
const TaskSpec& find_task(const std::string& id);

/// Folder holding the model files: $MICE_ASSETS when set and not empty, otherwise the
/// folder compiled into the library (deep/envs/assets of the source tree).
std::string asset_dir();

/// Loads and compiles an MJCF file. Throws InputError with MuJoCo's message when the
/// file is missing or does not compile. The caller owns the result (mj_deleteModel).
mjModel* load_mjcf(const std::string& path);

/// Loads and compiles MJCF text held in memory (through a MuJoCo virtual file named
/// `name`). Throws InputError with MuJoCo's message when it does not compile.
mjModel* load_mjcf_text(const std::string& xml, const std::string& name);

struct NavIds;

/// A task with its compiled model: immutable after construction, shared by all the
/// environments (and threads) that run it.
class TaskModel {
 public:
  /// Compiles the model file of `spec` from asset_dir(); for a navigation task, the
  /// whole world (robot file plus the task's objects, docs/navigation.md 6).
  explicit TaskModel(const TaskSpec& spec);
  ~TaskModel();
  TaskModel(const TaskModel&) = delete;
  TaskModel& operator=(const TaskModel&) = delete;

  /// The task description.
  const TaskSpec& spec() const { return spec_; }
  /// The compiled model (read-only).
  const mjModel* model() const { return model_; }
  /// Environment time step, timestep * frame_skip.
  double dt() const { return dt_; }
  /// Observation size (11, 17, 17, 27, 8, 376; navigation 60, 72, 28, 40).
  int obs_dim() const { return obs_dim_; }
  /// Action size, the number of actuators.
  int act_dim() const { return act_dim_; }
  /// Body id of "torso" (the position source of Ant).
  int torso_id() const { return torso_id_; }
  /// Sum of all body masses (the denominator of Humanoid's mass centre).
  double total_mass() const { return total_mass_; }
  /// Navigation tasks: ids and addresses in the compiled world (null for velocity tasks).
  const NavIds* nav() const { return nav_.get(); }

 private:
  TaskSpec spec_;
  mjModel* model_ = nullptr;
  double dt_ = 0.0;
  int obs_dim_ = 0;
  int act_dim_ = 0;
  int torso_id_ = -1;
  double total_mass_ = 0.0;
  std::unique_ptr<const NavIds> nav_;
};

/// Loads the model of task `id` (find_task, then TaskModel).
std::shared_ptr<const TaskModel> load_task(const std::string& id);

}  // namespace mice::deep
