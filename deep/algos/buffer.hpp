// The on-policy rollout buffer: one epoch of transitions of every environment, with
// GAE for the reward and for the cost (docs/parity.md 1.4).
#pragma once

#include <cstdint>

#include "lib/comm.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// GAE and advantage-normalization settings shared by every on-policy algorithm.
struct GaeParams {
  double gamma = 0.99;  ///< discount of reward and cost (docs/parity.md 1.4; cost_gamma unused)
  double lam = 0.95;    ///< GAE lambda of the reward (docs/parity.md 1.4: lam)
  double lam_c = 0.95;  ///< GAE lambda of the cost (docs/parity.md 1.4: lam_c)
  bool standardize_reward_adv = true;  ///< A_r <- (A_r - mean) / (std + 1e-8) (docs/parity.md 1.4)
  bool center_cost_adv = true;         ///< A_c <- A_c - mean, no division (docs/parity.md 1.4)
};

/// Transitions of `num_envs` environments for `steps_per_env` steps each, stored
/// environment-major (row e * steps_per_env + t), so every environment's paths are
/// contiguous. All memory is allocated once by the constructor.
///
/// Use per epoch: clear(); per step and environment store(); when an environment's
/// trajectory ends (termination, truncation or the end of the epoch) finish_path()
/// with the value to bootstrap from (0 on termination, V(final observation) on
/// truncation, V(s_T) at the end of the epoch); then compute_advantages().
class RolloutBuffer {
 public:
  RolloutBuffer() = default;
  RolloutBuffer(Index num_envs, Index steps_per_env, Index obs_dim, Index act_dim);

  Index num_envs() const { return num_envs_; }
  Index steps_per_env() const { return steps_; }
  /// Rows of a full epoch: num_envs * steps_per_env.
  Index size() const { return num_envs_ * steps_; }

  /// Forgets the stored epoch (keeps the memory).
  void clear();

  /// Row of environment e at step t.
  Index row(Index e, Index t) const { return e * steps_ + t; }
  /// Observations, actions (size() rows each) for writing during the rollout.
  RowMat& obs() { return obs_; }
  RowMat& actions() { return act_; }

  /// Stores the scalars of step t of environment e (obs and actions are written by
  /// the caller into obs()/actions() at row(e, t)).
  void store(Index e, Index t, double log_prob, double reward, double cost, double value_r,
             double value_c);
  /// The same without the values, which the caller writes into values_r()/values_c()
  /// before finishing the paths (the trainer evaluates the critics once per epoch).
  /// `raw_cost` is the environment's cost before any cost normalization (the default:
  /// `cost` itself); the GAE reads `cost`, raw_costs() keeps the other.
  void store(Index e, Index t, double log_prob, double reward, double cost);
  void store(Index e, Index t, double log_prob, double reward, double cost, double raw_cost);
  /// Critic values (size() rows) for writing after the rollout.
  Vec& values_r() { return val_r_; }
  Vec& values_c() { return val_c_; }

  /// Whether the cost GAE adds intrinsic() to the extrinsic cost (MICE, eq. 19). Off by
  /// default: the cost GAE runs on costs() alone.
  void use_intrinsic(bool on) { use_intrinsic_ = on; }
  /// The per-row intrinsic term of the cost GAE (size() rows, zero until written):
  /// delta^EI_t = c^E_t + intrinsic_t + gamma V_C(s_{t+1}) - V_C(s_t).
  Vec& intrinsic() { return intr_; }
  const Vec& intrinsic() const { return intr_; }

  /// Ends the open path of environment e after step `t_end` (inclusive): computes the
  /// GAE advantages and the TD(lambda) targets A + V over the path, bootstrapping with
  /// last_value_r / last_value_c (the cost series is c^E + intrinsic with use_intrinsic).
  void finish_path(Index e, Index t_end, double last_value_r, double last_value_c,
                   const GaeParams& params);

  /// After every path is finished: normalizes the advantages over the whole epoch as
  /// `params` says (mean and the population std over all rows, of every rank of `comm`).
  void normalize_advantages(const GaeParams& params, Comm& comm = serial_comm());

  const RowMat& obs() const { return obs_; }
  const RowMat& actions() const { return act_; }
  const Vec& log_probs() const { return logp_; }
  const Vec& rewards() const { return rew_; }
  const Vec& costs() const { return cost_; }
  /// The environment's costs before cost normalization (equal to costs() without it):
  /// what is compared with the cost limit d (MICE's flashbulb memory).
  const Vec& raw_costs() const { return raw_cost_; }
  const Vec& values_r() const { return val_r_; }
  const Vec& values_c() const { return val_c_; }
  const Vec& adv_r() const { return adv_r_; }
  const Vec& adv_c() const { return adv_c_; }
  const Vec& target_r() const { return ret_r_; }
  const Vec& target_c() const { return ret_c_; }
  /// Rows stored so far whose path is finished.
  Index finished_rows() const;

 private:
  // GAE over rows [begin, end) of one series with bootstrap value `last`.
  static void gae(const Vec& x, const Vec& v, Index begin, Index end, double last, double gamma,
                  double lam, Vec& adv, Vec& ret);

  Index num_envs_ = 0, steps_ = 0;
  RowMat obs_, act_;
  Vec logp_, rew_, cost_, raw_cost_, val_r_, val_c_, adv_r_, adv_c_, ret_r_, ret_c_;
  Vec intr_, cost_ei_;  // intrinsic term and c^E + intrinsic (MICE)
  bool use_intrinsic_ = false;
  std::vector<Index> path_start_;  // first step of the open path of each environment
};

}  // namespace mice::deep
