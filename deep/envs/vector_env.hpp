// A batch of environments of one task (either family), stepped together on a fixed
// thread pool.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "deep/envs/env.hpp"
#include "lib/thread_pool.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// N environments sharing one TaskModel, each with its own mjData and random engine;
/// the task's family picks the environment class (make_env).
///
/// Seeding: reset(seed) seeds environment i with derive_seed(seed, i). Later episodes
/// of environment i continue its own stream. Environment i is always computed from
/// its own state and action only, so every output is bit-identical for any number
/// of threads.
///
/// Autoreset (the Gymnasium 0.28 / Safety-Gymnasium vector semantics OmniSafe uses):
/// when step() ends an episode of environment i (terminated or truncated), row i of
/// final_observations() receives its last observation, the environment is reset at
/// once, and row i of observations() is the first observation of the new episode.
/// The reward, cost, flags and info of row i are those of the finished step.
///
/// Actions are a num_envs x act_dim matrix; a wrong shape or a non-finite entry throws
/// InputError before any environment steps.
class VectorEnv {
 public:
  /// Creates `num_envs` environments of `task` and a pool of `num_threads` threads
  /// (clamped to num_envs). Throws InputError unless num_envs >= 1 and num_threads >= 1.
  VectorEnv(std::shared_ptr<const TaskModel> task, Index num_envs, int num_threads);
  /// Creates `num_envs` environments of `task` stepped on a pool shared with other work
  /// (a trainer's update); its threads beyond num_envs get empty chunks.
  VectorEnv(std::shared_ptr<const TaskModel> task, Index num_envs,
            std::shared_ptr<ThreadPool> pool);
  /// Loads task `id` (see load_task) and creates the environments.
  VectorEnv(const std::string& id, Index num_envs, int num_threads);

  /// Resets every environment: environment i with seed derive_seed(seed, first + i),
  /// where `first` is the global index of environment 0 (a data-parallel rank's share
  /// of a larger vector env gets the seeds that environments have in the whole).
  void reset(std::uint64_t seed, Index first = 0);
  /// Steps every environment with its row of `actions`, resetting the ones that end.
  void step(const RowMat& actions);

  /// Number of environments.
  Index num_envs() const { return static_cast<Index>(envs_.size()); }
  /// Threads stepping them.
  int num_threads() const { return pool_->size(); }
  /// Observation and action sizes.
  int obs_dim() const { return task_->obs_dim(); }
  int act_dim() const { return task_->act_dim(); }
  /// The shared task model.
  const TaskModel& task() const { return *task_; }

  /// Current observations, num_envs x obs_dim.
  const RowMat& observations() const { return obs_; }
  /// Last observations of the episodes that ended in the last step (other rows stale).
  const RowMat& final_observations() const { return final_obs_; }
  /// Rewards and costs of the last step.
  const Vec& rewards() const { return rewards_; }
  const Vec& costs() const { return costs_; }
  /// Episode-end flags of the last step (1 or 0).
  const std::vector<std::uint8_t>& terminated() const { return terminated_; }
  const std::vector<std::uint8_t>& truncated() const { return truncated_; }
  /// Info of the last step of each environment.
  const std::vector<StepInfo>& infos() const { return infos_; }
  /// Environment i (for tests and diagnostics).
  const Env& env(Index i) const { return *envs_[static_cast<std::size_t>(i)]; }

 private:
  std::shared_ptr<const TaskModel> task_;
  std::vector<std::unique_ptr<Env>> envs_;
  std::shared_ptr<ThreadPool> pool_;
  RowMat obs_, final_obs_;
  Vec rewards_, costs_;
  std::vector<std::uint8_t> terminated_, truncated_;
  std::vector<StepInfo> infos_;
};

}  // namespace mice::deep
