#include "lib/cost_model/release.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"
#include "lib/rng.hpp"

namespace mice::cost {

ReleaseEmbedding::ReleaseEmbedding(Index obs_dim, Index out_dim, std::uint64_t seed) {
  if (obs_dim < 1 || out_dim < 1) throw InputError("cost.release_dim", "dimensions must be >= 1");
  Rng rng(seed);
  const double bound = 1.0 / std::sqrt(static_cast<double>(obs_dim));
  W_.resize(out_dim, obs_dim);
  b_.resize(out_dim);
  for (Index j = 0; j < obs_dim; ++j)
    for (Index i = 0; i < out_dim; ++i) W_(i, j) = uniform(rng, -bound, bound);
  for (Index i = 0; i < out_dim; ++i) b_[i] = uniform(rng, -bound, bound);
}

Vec ReleaseEmbedding::apply(const Eigen::Ref<const Vec>& obs) const {
  Vec out(W_.rows());
  apply(obs, out);
  return out;
}

void ReleaseEmbedding::apply(const Eigen::Ref<const Vec>& obs, Eigen::Ref<Vec> out) const {
  if (obs.size() != W_.cols() || out.size() != W_.rows())
    throw InputError("cost.release_embedding", "observation has " + std::to_string(obs.size()) +
                                                   " entries, expected " +
                                                   std::to_string(W_.cols()));
  out.noalias() = W_ * obs;
  out += b_;
}

double release_kernel(std::vector<double> dist, Index k, double offset, double eps) {
  return release_kernel_in_place(dist, k, offset, eps);
}

double release_kernel_in_place(std::vector<double>& dist, Index k, double offset, double eps) {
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
  return release_kernel_in_place(dist_, params_.release_k, params_.release_offset,
                                 params_.release_eps);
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

Json KnnMemory::to_json() const {
  const Index dim = states_.empty() ? 0 : states_.front().size();
  Vec flat(size() * dim);
  for (Index i = 0; i < size(); ++i) flat.segment(i * dim, dim) = states_[std::size_t(i)];
  return Json{
      {"dim", dim}, {"next", next_}, {"states", nn::pack_doubles(flat.data(), flat.size())}};
}

void KnnMemory::load_json(const Json& j, const std::string& where) {
  const Index dim = nn::json_to_index(j, "dim", where, 0);
  if (dim > (Index{1} << 16)) throw InputError(where + ".dim", "is implausibly large");
  const Vec flat = nn::unpack_doubles(j, "states", where);
  const Index n = dim > 0 ? flat.size() / dim : 0;
  if (dim > 0 ? flat.size() % dim != 0 : flat.size() != 0)
    throw InputError(where + ".states", "is not a whole number of states");
  if (n > params_.release_buffer) throw InputError(where + ".states", "exceeds release_buffer");
  const Index next = nn::json_to_index(j, "next", where, 0);
  if (next >= std::max<Index>(n, 1)) throw InputError(where + ".next", "out of range");
  states_.clear();
  for (Index i = 0; i < n; ++i) states_.emplace_back(flat.segment(i * dim, dim));
  next_ = static_cast<std::size_t>(next);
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
