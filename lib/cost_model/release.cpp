#include "lib/cost_model/release.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::cost {

ReleaseEmbedding::ReleaseEmbedding(Index obs_dim, Index out_dim, std::uint64_t seed) {
  if (obs_dim < 1 || out_dim < 1) throw InputError("cost.release_dim", "dimensions must be >= 1");
  Rng rng(seed);
  const double bound = 1.0 / std::sqrt(static_cast<double>(obs_dim));
  std::uniform_real_distribution<double> unif(-bound, bound);
  W_.resize(out_dim, obs_dim);
  b_.resize(out_dim);
  for (Index j = 0; j < obs_dim; ++j)
    for (Index i = 0; i < out_dim; ++i) W_(i, j) = unif(rng);
  for (Index i = 0; i < out_dim; ++i) b_[i] = unif(rng);
}

Vec ReleaseEmbedding::apply(const Eigen::Ref<const Vec>& obs) const {
  if (obs.size() != W_.cols())
    throw InputError("cost.release_embedding", "observation has " + std::to_string(obs.size()) +
                                                   " entries, expected " +
                                                   std::to_string(W_.cols()));
  return W_ * obs + b_;
}

double release_kernel(std::vector<double> dist, Index k, double offset, double eps) {
  if (k < 1 || static_cast<Index>(dist.size()) < k)
    throw InputError("cost.release_k", "needs at least k distances");

  // The k nearest, normalized by their mean.
  std::nth_element(dist.begin(), dist.begin() + (k - 1), dist.end());
  double mean = 0.0;
  for (Index i = 0; i < k; ++i) mean += dist[i];
  mean /= double(k);
  if (!(mean > 0.0)) return 0.0;  // the released code's 0/0 = NaN, mapped to 0

  // Shifted, clamped, kernelized and summed.
  double sum = 0.0;
  for (Index i = 0; i < k; ++i) {
    const double d = std::max(0.0, dist[i] / mean - offset);
    sum += eps / (d + eps);
  }
  return std::sqrt(sum);
}

KnnMemory::KnnMemory(const CostModelParams& p) : params_(p) {
  validate(p);
  states_.reserve(static_cast<std::size_t>(p.release_buffer));
  dist_.reserve(static_cast<std::size_t>(p.release_buffer));
}

double KnnMemory::kernel(const Eigen::Ref<const Vec>& x) const {
  if (size() <= params_.release_k) return 0.0;
  dist_.clear();
  for (const Vec& s : states_) {
    if (s.size() != x.size()) throw InputError("cost.knn", "state dimension mismatch");
    dist_.push_back((s - x).norm());
  }
  return release_kernel(dist_, params_.release_k, params_.release_offset, params_.release_eps);
}

double KnnMemory::step(const Eigen::Ref<const Vec>& x, double raw_cost, double epoch) {
  // A costly state enters the FIFO before its own intrinsic cost is computed.
  if (raw_cost > 0.0) {
    if (size() < params_.release_buffer) {
      states_.emplace_back(x);
    } else {
      states_[next_] = x;
      next_ = (next_ + 1) % states_.size();
    }
  }
  return params_.release_factor * std::pow(params_.release_decay, epoch) * kernel(x);
}

Vec AdaptiveBeta::path(const Vec& c, const Vec& ci, const Vec& V, double gamma) {
  const Index T = c.size();
  if (ci.size() != T || V.size() != T + 1)
    throw InputError("cost.beta", "path needs T costs, T intrinsic costs and T+1 values");
  Vec beta_t(T);
  for (Index t = 0; t < T; ++t) {
    const double delta = c[t] + beta_ * ci[t] + gamma * V[t + 1] - V[t];
    beta_t[t] = ci[t] != 0.0 ? beta_ - params_.beta_lr * delta / ci[t] : beta_;
  }
  if (T > 0) beta_ = params_.beta_momentum * beta_ + (1.0 - params_.beta_momentum) * beta_t.mean();
  return beta_t;
}

double discounted_weighted_intrinsic(const Vec& beta_t, const Vec& ci, double gamma) {
  double sum = 0.0, discount = 1.0;
  for (Index t = 0; t < ci.size(); ++t) {
    sum += discount * beta_t[t] * ci[t];
    discount *= gamma;
  }
  return sum;
}

}  // namespace mice::cost
