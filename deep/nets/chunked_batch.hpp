// Whole-batch computations of the policy and the critics (an epoch's 20,000 rows),
// split into fixed blocks of rows that run on a thread pool.
#pragma once

#include <vector>

#include "deep/nets/critic.hpp"
#include "deep/nets/gaussian_policy.hpp"
#include "lib/thread_pool.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// Rows per block. Results depend on it (the order in which per-block sums are
/// added), never on the number of threads: block k is always rows
/// [k * kBlockRows, (k + 1) * kBlockRows) and the blocks' shares are added in order.
inline constexpr Index kBlockRows = 1000;

/// Full-batch policy and critic passes over a batch of up to max_rows rows, block by
/// block on `pool`. Each block has its own workspaces, so what a forward pass leaves for
/// its backward pass is kept per block, exactly as one whole-batch workspace keeps it.
/// Per-row outputs are written in place; per-parameter sums (gradients, Fisher-vector
/// products) are the blocks' shares added in block order. Allocates only in the
/// constructor.
class ChunkedBatch {
 public:
  ChunkedBatch() = default;
  /// Workspaces for the passes of `policy` and/or `critic` (either may be null: that
  /// network's passes are then refused) over batches of up to max_rows rows.
  ChunkedBatch(const GaussianPolicy* policy, const Critic* critic, Index max_rows);

  /// Largest batch.
  Index max_rows() const { return max_rows_; }

  /// log pi(a_i|s_i) for every row into `out`; keeps each block's forward pass.
  void log_prob(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs, const RowMat& act,
                Vec& out);
  /// After log_prob on the same rows: adds d(sum_i w_i log pi(a_i|s_i))/dtheta to `grad`.
  void log_prob_backward(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& act,
                         const Vec& weights, Vec& grad);
  /// Means mu(s_i) into `out` (rows x act_dim).
  void mean(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs, RowMat& out);
  /// KL(old || pi) per row into `per_sample`; returns its mean.
  double kl(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs, const RowMat& old_mean,
            const Vec& old_log_std, Vec& per_sample);
  /// The same blocks on the calling thread alone (bit-identical to the pooled call), for a
  /// KL computed inside a task that already runs on one of the pool's threads.
  double kl(const GaussianPolicy& pi, const RowMat& obs, const RowMat& old_mean,
            const Vec& old_log_std, Vec& per_sample);
  /// out = F v of the whole batch (GaussianPolicy::fisher_vector_product, block shares).
  /// With reuse_forward, the blocks' forward passes of the last call on the same rows
  /// and parameters are reused (CPO's conjugate gradient after the surrogates).
  /// With total_rows > 0 the rows are a share of a batch of total_rows rows (one
  /// rank's share): out is their part of that batch's F v.
  void fisher_vector_product(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs,
                             const Vec& v, Vec& out, bool reuse_forward = false,
                             Index total_rows = 0);
  /// V_r(s_i) and V_c(s_i) of the rows [0, rows) of `obs` into out_r and out_c.
  void values(ThreadPool& pool, const Critic& reward, const Critic& cost, const RowMat& obs,
              Index rows, Vec& out_r, Vec& out_c);

 private:
  // Number of blocks of a batch of `rows` rows; throws when rows exceeds max_rows or
  // the workspaces of the policy (or of the critic) were not planned.
  Index blocks(Index rows, bool policy) const;
  // Runs fn(k, begin, size) for every block k of `rows` rows on the pool (null: on the
  // calling thread, in block order).
  template <typename Fn>
  void for_blocks(ThreadPool* pool, Index rows, bool policy, Fn fn);
  // KL(old || pi) per row of the blocks, on `pool` or (null) the calling thread.
  double kl_blocks(ThreadPool* pool, const GaussianPolicy& pi, const RowMat& obs,
                   const RowMat& old_mean, const Vec& old_log_std, Vec& per_sample);
  // Adds the first n_blocks shares in block order into `out`.
  void add_shares(Index n_blocks, Vec& out) const;

  Index max_rows_ = 0;
  std::vector<PolicyWorkspace> pws_;
  std::vector<CriticWorkspace> cws_;
  std::vector<Vec> share_;  // per-block gradient or F v share (policy parameters)
};

}  // namespace mice::deep
