// What CPO and TRPO share, as OmniSafe's NaturalPG runs it (docs/parity.md 2.2 steps 1-5,
// 9-10): whole-batch passes of the policy at theta_k, Fisher-vector products with
// damping, conjugate gradients, the surrogates and mean KL of a trial step, and the
// critics' minibatch passes after the policy step. Every sum over the batch is
// all-reduced over the ranks.
#pragma once

#include "deep/algos/common.hpp"

namespace mice::deep {

/// The critics' mean minibatch losses of one update.
struct CriticLosses {
  double reward = 0.0, cost = 0.0, cost2 = 0.0;  ///< cost2: the twin cost critic only
};

/// The trial a backtracking line search took.
struct Backtrack {
  int trial = -1;             ///< 0-based index of the accepted trial (-1: none)
  double fraction = 0.0;      ///< its step fraction (0: no step)
  double kl = 0.0;            ///< its mean KL
  double lr = 0.0, lc = 0.0;  ///< its reward and cost surrogates
};

/// Buffers for one batch size, allocated on the first update and reused.
class NaturalGradient {
 public:
  /// Sizes the buffers for `b` when it is larger than before and takes the update's pool
  /// and ranks; critic minibatches of `critic_batch` rows (per rank as ctx says).
  void begin(const RolloutBuffer& b, const UpdateContext& ctx, const Agent& agent,
             Index critic_batch);

  /// Remembers pi_k (its means and log std over the batch) for mean_kl.
  void remember_old(const GaussianPolicy& pi, const RolloutBuffer& b);
  /// The importance ratios pi / pi_k of the policy's current parameters (in ratios()),
  /// and the surrogates mean(ratio A_r), mean(ratio A_c) over every rank's rows.
  void surrogates(const GaussianPolicy& pi, const RolloutBuffer& b, double& lr, double& lc);
  /// The gradient of mean(ratio adv) at the ratios of the last surrogates() into `grad`,
  /// for `adv` one value per row of this rank.
  void surrogate_gradient(const GaussianPolicy& pi, const RolloutBuffer& b, const Vec& adv,
                          Vec& grad);
  /// Mean KL(pi_k || pi) over every rank's rows (per-row values of the last call kept).
  double mean_kl(const GaussianPolicy& pi, const RolloutBuffer& b);
  /// Solves (H + damping I) x = rhs by OmniSafe's conjugate gradients (docs/parity.md
  /// 2.2 step 4): from x = 0, at most `iters` iterations, stop when ||r|| < 1e-10, 1e-6
  /// added to the denominators. H is the Fisher matrix at theta_k (the forward pass kept
  /// from the last surrogates() at theta_k).
  void conjugate_gradient(const GaussianPolicy& pi, const RowMat& obs, const Vec& rhs, int iters,
                          double damping, Vec& x);
  /// (H + damping I) v into `out`, over every rank's rows.
  void hvp(const GaussianPolicy& pi, const RowMat& obs, const Vec& v, double damping, Vec& out);
  /// Backtracking on the full batch (docs/parity.md 2.2 step 9): trials theta0 + f step
  /// for f = 1, decay, decay^2, ... (at most `trials`), each with its surrogates and mean
  /// KL; the first for which accept(lr, lc, kl) holds is taken, none: theta0. Leaves the
  /// policy there and returns the trial.
  template <typename Accept>
  Backtrack backtrack(GaussianPolicy& pi, const RolloutBuffer& b, const Vec& theta0,
                      const Vec& step, int trials, double decay, Accept accept) {
    Backtrack out;
    double frac = 1.0;
    for (int k = 0; k < trials; ++k, frac *= decay) {
      pi.params() = theta0 + frac * step;
      double tr, tc;
      surrogates(pi, b, tr, tc);
      const double trial_kl = mean_kl(pi, b);
      if (accept(tr, tc, trial_kl)) {
        out = {k, frac, trial_kl, tr, tc};
        break;
      }
    }
    pi.params() = theta0 + out.fraction * step;
    return out;
  }

  /// `iters` passes of both critics (and the twin) over shuffled minibatches, on the same
  /// order, as two networks of one pass (docs/parity.md 2.2 step 10); returns their mean
  /// losses.
  CriticLosses train_critics(Agent& agent, const RolloutBuffer& b, Rng& rng, int iters,
                             double max_grad_norm);

  const Vec& ratios() const { return ratios_; }
  /// Rows of every rank's batch.
  Index total_rows() const { return n_total_; }
  ThreadPool& pool() const { return *pool_; }
  Comm& comm() const { return *comm_; }

 private:
  ThreadPool* pool_ = nullptr;  // of the current update
  Comm* comm_ = nullptr;        // of the current update
  Index n_total_ = 0;
  ChunkedBatch batch_;
  CriticTask reward_task_, cost_task_, cost2_task_;
  RowMat old_mean_;
  Vec old_log_std_, logp_, ratios_, scaled_, kl_, cg_r_, cg_d_, cg_z_;
  GradientExchange exchange_;  // the critics' gradients of one minibatch, all-reduced together
};

}  // namespace mice::deep
