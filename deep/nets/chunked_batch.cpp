#include "deep/nets/chunked_batch.hpp"

#include <algorithm>

#include "lib/error.hpp"

namespace mice::deep {

ChunkedBatch::ChunkedBatch(const GaussianPolicy* policy, const Critic* critic, Index max_rows)
    : max_rows_(max_rows) {
  if (max_rows < 1) throw InputError("chunked batch", "needs at least one row");
  const Index n = (max_rows + kBlockRows - 1) / kBlockRows;
  const Index rows = std::min(max_rows, kBlockRows);
  for (Index k = 0; k < n; ++k) {
    if (policy) {
      pws_.push_back(policy->workspace(rows));
      share_.push_back(Vec::Zero(policy->num_params()));
    }
    if (critic) cws_.push_back(critic->workspace(rows));
  }
}

Index ChunkedBatch::blocks(Index rows, bool policy) const {
  if (policy ? pws_.empty() : cws_.empty())
    throw InputError("chunked batch",
                     policy ? "has no policy workspaces" : "has no critic workspaces");
  if (rows > max_rows_ || rows < 0)
    throw InputError("chunked batch", "batch of " + std::to_string(rows) +
                                          " rows, planned for at most " +
                                          std::to_string(max_rows_));
  return (rows + kBlockRows - 1) / kBlockRows;
}

template <typename Fn>
void ChunkedBatch::for_blocks(ThreadPool* pool, Index rows, bool policy, Fn fn) {
  auto body = [&](Index first, Index last) {
    for (Index k = first; k < last; ++k) {
      const Index begin = k * kBlockRows;
      fn(k, begin, std::min(kBlockRows, rows - begin));
    }
  };
  const Index n = blocks(rows, policy);
  if (pool != nullptr)
    pool->parallel_for(n, body);
  else
    body(0, n);
}

void ChunkedBatch::add_shares(Index n_blocks, Vec& out) const {
  for (Index k = 0; k < n_blocks; ++k) out += share_[static_cast<std::size_t>(k)];
}

void ChunkedBatch::log_prob(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs,
                            const RowMat& act, Vec& out) {
  out.resize(obs.rows());
  for_blocks(&pool, obs.rows(), true, [&](Index k, Index begin, Index size) {
    pi.log_prob(obs.middleRows(begin, size), act.middleRows(begin, size),
                pws_[static_cast<std::size_t>(k)], out.segment(begin, size));
  });
}

void ChunkedBatch::log_prob_backward(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& act,
                                     const Vec& weights, Vec& grad) {
  const Index rows = weights.size();
  for_blocks(&pool, rows, true, [&](Index k, Index begin, Index size) {
    Vec& share = share_[static_cast<std::size_t>(k)];
    share.setZero();
    pi.log_prob_backward(act.middleRows(begin, size), weights.segment(begin, size),
                         pws_[static_cast<std::size_t>(k)], share);
  });
  add_shares(blocks(rows, true), grad);
}

void ChunkedBatch::mean(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs,
                        RowMat& out) {
  out.resize(obs.rows(), pi.act_dim());
  for_blocks(&pool, obs.rows(), true, [&](Index k, Index begin, Index size) {
    out.middleRows(begin, size) =
        pi.mean(obs.middleRows(begin, size), pws_[static_cast<std::size_t>(k)]);
  });
}

double ChunkedBatch::kl(ThreadPool& pool, const GaussianPolicy& pi, const RowMat& obs,
                        const RowMat& old_mean, const Vec& old_log_std, Vec& per_sample) {
  return kl_blocks(&pool, pi, obs, old_mean, old_log_std, per_sample);
}

double ChunkedBatch::kl(const GaussianPolicy& pi, const RowMat& obs, const RowMat& old_mean,
                        const Vec& old_log_std, Vec& per_sample) {
  return kl_blocks(nullptr, pi, obs, old_mean, old_log_std, per_sample);
}

double ChunkedBatch::kl_blocks(ThreadPool* pool, const GaussianPolicy& pi, const RowMat& obs,
                               const RowMat& old_mean, const Vec& old_log_std, Vec& per_sample) {
  per_sample.resize(obs.rows());
  for_blocks(pool, obs.rows(), true, [&](Index k, Index begin, Index size) {
    pi.kl(obs.middleRows(begin, size), old_mean.middleRows(begin, size), old_log_std,
          pws_[static_cast<std::size_t>(k)], per_sample.segment(begin, size));
  });
  return per_sample.mean();
}

void ChunkedBatch::fisher_vector_product(ThreadPool& pool, const GaussianPolicy& pi,
                                         const RowMat& obs, const Vec& v, Vec& out,
                                         bool reuse_forward, Index total_rows) {
  const Index rows = obs.rows(), total = total_rows > 0 ? total_rows : rows;
  for_blocks(&pool, rows, true, [&](Index k, Index begin, Index size) {
    pi.fisher_vector_product(obs.middleRows(begin, size), v, pws_[static_cast<std::size_t>(k)],
                             share_[static_cast<std::size_t>(k)], total, reuse_forward);
  });
  out.setZero(pi.num_params());
  add_shares(blocks(rows, true), out);
}

void ChunkedBatch::values(ThreadPool& pool, const Critic& reward, const Critic& cost,
                          const RowMat& obs, Index rows, Vec& out_r, Vec& out_c) {
  for_blocks(&pool, rows, false, [&](Index k, Index begin, Index size) {
    CriticWorkspace& ws = cws_[static_cast<std::size_t>(k)];
    out_r.segment(begin, size) = reward.values(obs.middleRows(begin, size), ws);
    out_c.segment(begin, size) = cost.values(obs.middleRows(begin, size), ws);
  });
}

}  // namespace mice::deep
