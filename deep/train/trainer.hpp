// The on-policy training loop of one run: rollout on the vector env with batched policy
// and critic forward passes, GAE, the algorithm's update, the epoch's log row, and the
// complete state as a checkpoint (so that a resumed run continues bit for bit).
#pragma once

#include <memory>
#include <vector>

#include "deep/algos/buffer.hpp"
#include "deep/algos/common.hpp"
#include "deep/algos/episode_window.hpp"
#include "deep/algos/mice.hpp"
#include "deep/algos/saute.hpp"
#include "deep/envs/vector_env.hpp"
#include "deep/nets/chunked_batch.hpp"
#include "deep/nets/normalizer.hpp"
#include "deep/train/config.hpp"
#include "lib/comm.hpp"

namespace mice::deep {

/// Builds the algorithm named by the config.
std::unique_ptr<Algorithm> make_algorithm(const TrainConfig& config);

/// One run's mutable state and the loop over its epochs. Everything is allocated by the
/// constructor; run_epoch allocates only the log row.
///
/// Random streams (all derived from config.seed): the initial weights; the action
/// noise; the minibatch shuffles; the environments, reset at the start of every epoch
/// with a seed derived from the run seed and the epoch (OmniSafe resets every epoch,
/// docs/parity.md 1.1), so no simulator state has to be saved.
///
/// Data parallelism: with a Comm of N processes (ranks), rank r steps environments
/// [r E / N, (r + 1) E / N) of the config's E, each seeded and sampled exactly as that
/// environment is in a one-process run (per-environment action streams). The
/// normalizer is updated with every step's observations of all ranks, the episode
/// window with all ranks' episodes in (step, environment) order, and the algorithms
/// all-reduce their sums, so every rank takes the same update. Rank 0 writes the run.
class Trainer {
 public:
  /// Throws InputError when the config is invalid, cannot be split over comm's ranks
  /// (more ranks than environments, a minibatch that is not a multiple of the ranks),
  /// or differs between ranks.
  explicit Trainer(const TrainConfig& config, Comm& comm = serial_comm());

  const TrainConfig& config() const { return config_; }
  /// Epochs finished so far.
  std::int64_t epoch() const { return epoch_; }
  std::int64_t total_env_steps() const { return epoch_ * config_.steps_per_epoch; }
  const Agent& agent() const { return agent_; }
  /// The Saute or Simmer safety state (null for every other algorithm).
  const SafetyState* safety_state() const { return saute_.get(); }
  /// The last epoch's rollout (rewards and costs as the update saw them, raw costs).
  const RolloutBuffer& buffer() const { return buffer_; }
  const RunningNormalizer& normalizer() const { return normalizer_; }
  /// The scalar normalizers of rewards and costs (reward_normalize, cost_normalize;
  /// untouched when their key is off).
  const RunningNormalizer& reward_normalizer() const { return reward_norm_; }
  const RunningNormalizer& cost_normalizer() const { return cost_norm_; }

  /// Runs the next epoch and fills `row` with its metrics (Time/* columns are wall
  /// clock; everything else is a function of the seed). Throws NumericalError when the
  /// policy's actions, a parameter or a loss becomes non-finite (the state is then not
  /// to be checkpointed).
  void run_epoch(LogRow& row);

  /// Steps the trainer's own vector env `steps` times in all (rounded up to whole
  /// steps of every environment) with the policy's sampled actions and nothing else: no
  /// storage, no normalizer update, no learning. Returns env steps per second. Leaves the
  /// run's state as it was (a private copy of the action stream; the envs are reset at
  /// the next epoch anyway). The baseline of `mice bench train`.
  double raw_steps_per_second(Index steps);

  /// The processes of this run.
  Comm& comm() const { return *comm_; }

  /// Whether the run computes an intrinsic cost (a MICE algorithm).
  bool has_intrinsic() const { return mice_ != nullptr; }
  /// The last epoch's mean c^I by step index within the episode (bins of
  /// MiceCost::kStepBin steps) as a row: Train/Epoch, then Step/0, Step/50, ...
  void intrinsic_profile(LogRow& row) const;

  /// The complete state after epoch(): weights, optimizers, normalizer, window,
  /// random engines (of every environment and rank), algorithm state. A collective:
  /// every rank calls it; every rank gets the whole checkpoint.
  Json checkpoint() const;
  /// Restores a checkpoint of a run with the same configuration. Throws InputError
  /// naming the field when it is malformed or belongs to another configuration.
  void restore(const Json& j, const std::string& where);

 private:
  // The MICE cost model of this run's configuration (fresh run data).
  std::unique_ptr<MiceCost> make_mice() const;

  // The networks' input for rows of raw observations of this rank's environments
  // [e0, e0 + raw.rows()): normalized (obs_normalize), with Saute's z appended as the
  // last column for Saute and Simmer (z is not normalized, as in OmniSafe's adapter).
  void network_input(const RowMat& raw, Index e0, RowMat& out);

  // One epoch of experience into buffer_; returns the mean cost per step.
  double rollout();

  // Values of every stored observation and of the bootstrap observations, then GAE
  // over every path recorded by the rollout.
  void finish_paths();

  // Both critics' values of rows [0, n) of obs into v_r and v_c; with a twin cost critic
  // V_C = max of the two (twin_scratch_ holds the second one's).
  void critic_values(ChunkedBatch& batch, const RowMat& obs, Index n, Vec& v_r, Vec& v_c);

  // Paper section 4.1: V_C(s_0) of fresh episodes' starts and their Monte Carlo discounted
  // cost under the current policy (own environments and streams: the run's are untouched).
  void estimate_cost_value(LogRow& row);

  // Throws NumericalError naming the first non-finite parameter or loss of the update.
  void check_finite(const LogRow& row) const;
  // Throws NumericalError unless every rank holds the same parameters (a fingerprint).
  void check_ranks_agree() const;
  // Updates the normalizer with the current observations of every rank's environments.
  void update_normalizer();
  // OmniSafe's RewardNormalize / CostNormalize on one step of this rank's environments:
  // the scalar normalizer takes every rank's values of the step (global order), then
  // `values` are standardized into `out` (raw while it has seen at most one sample).
  void normalize_step(RunningNormalizer& norm, const Vec& values, Vec& out);
  // Pushes this epoch's finished episodes of every rank into the window, in (step,
  // global environment) order.
  void push_episodes();

  // An episode finished in this epoch, with where and when, for the ordered merge.
  struct Finished {
    double step = 0, env = 0;
    Episode episode;
  };

  // Where a path of the rollout ended and what it bootstraps from.
  struct PathEnd {
    Index env = 0, t_end = 0;
    Index boot_row = -1;  // row of boot_obs_, or -1 for a termination (value 0)
  };

  TrainConfig config_;
  Comm* comm_;
  Index first_env_ = 0;  // global index of this rank's environment 0
  std::shared_ptr<ThreadPool> pool_;
  VectorEnv env_;
  Agent agent_;
  std::unique_ptr<Algorithm> algo_;
  std::unique_ptr<MiceCost> mice_;      // MICE algorithms only
  std::unique_ptr<SafetyState> saute_;  // Saute and Simmer only
  double mice_offset_ = 0.0;            // the epoch's constraint offset
  double mice_seconds_ = 0.0;           // wall time of the epoch's MICE step
  RunningNormalizer normalizer_;
  RunningNormalizer reward_norm_, cost_norm_;  // scalar (reward_normalize, cost_normalize)
  EpisodeWindow window_;
  RolloutBuffer buffer_;
  std::vector<Rng> sample_rngs_;  // one action stream per environment of this rank
  Rng update_rng_;
  std::int64_t epoch_ = 0;
  std::int64_t fault_epoch_ = 0;  // MICE_FAULT_NAN_EPOCH (tests), 0: none

  // Rollout scratch (num_envs rows), the recorded path ends and their bootstrap
  // observations, and the blocks of the whole-batch value pass.
  PolicyWorkspace pws_;
  ChunkedBatch values_;
  RowMat obs_, act_, final_raw_, final_obs_, boot_obs_;
  RowMat obs_scratch_, final_scratch_;  // normalized observations before z (Saute)
  std::vector<std::uint8_t> done_;      // this step's terminated-or-truncated (Saute)
  Vec logp_, ep_ret_, ep_cost_, ep_len_, boot_r_, boot_c_;
  std::vector<PathEnd> path_ends_;
  std::vector<PathSpan> spans_;    // the same paths as buffer rows (MICE)
  std::vector<Index> mice_begin_;  // first step of each environment's open path (MICE)
  Index boot_rows_ = 0;
  std::vector<Finished> finished_;
  // Fresh episodes of the estimation error: their environments, streams and scratch.
  std::unique_ptr<VectorEnv> est_env_;
  std::vector<Rng> est_rngs_;
  PolicyWorkspace est_pws_;
  ChunkedBatch est_values_;
  RowMat est_obs_, est_act_;
  Vec est_logp_, est_v_r_, est_v_c_, est_cost_;
  std::vector<char> est_done_;
  Vec twin_r_, twin_c_;  // the twin cost critic's pass (td3_cost_critic)
  RowMat global_obs_;    // every rank's observations of a step (several ranks only)
  RowMat step_in_, step_out_, global_step_;  // one step's rewards or costs as a column
  Vec step_r_, step_c_;                      // the normalized rewards and costs of a step
  std::vector<double> send_,
      gathered_;  // this rank's and every rank's finished episodes (several ranks only)
};

/// Observations normalized with frozen statistics (or copied when normalization is off).
void normalize_obs(const RunningNormalizer& n, bool enabled, const RowMat& in, RowMat& out);

}  // namespace mice::deep
