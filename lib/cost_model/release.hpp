// The intrinsic cost of the authors' released code (docs/parity.md 7): a FIFO of embedded
// unsafe states, a kNN kernel cost, and the adaptive weight beta of the cost advantage.
#pragma once

#include <cstdint>
#include <vector>

#include "lib/cost_model/params.hpp"
#include "lib/types.hpp"

namespace mice::cost {

/// The release embedding: a fixed random affine map x = W o + b to `release_dim`
/// dimensions, weights and bias uniform in +-1/sqrt(obs_dim) (an untrained linear layer).
class ReleaseEmbedding {
 public:
  ReleaseEmbedding(Index obs_dim, Index out_dim, std::uint64_t seed);
  /// Embeds one (normalized) observation.
  Vec apply(const Eigen::Ref<const Vec>& obs) const;
  /// The same into `out` (out_dim entries), without allocating.
  void apply(const Eigen::Ref<const Vec>& obs, Eigen::Ref<Vec> out) const;
  const Mat& weight() const { return W_; }
  const Vec& bias() const { return b_; }

 private:
  Mat W_;
  Vec b_;
};

/// The kNN kernel value ci of the released code for query distances `dist` to the
/// memory (any order, at least k of them): take the k smallest, divide by their mean,
/// subtract `offset` and clamp at 0, kernel = eps / (d + eps), ci = sqrt(sum of kernels).
/// A zero mean (all k neighbours at distance 0) gives a NaN there, mapped to 0.
double release_kernel(std::vector<double> dist, Index k, double offset, double eps);
/// The same on `dist` in place (reordered; no allocation).
double release_kernel_in_place(std::vector<double>& dist, Index k, double offset, double eps);

/// One environment's FIFO of the last `release_buffer` embedded states whose raw
/// extrinsic cost was > 0, and the intrinsic cost of a state against it.
class KnnMemory {
 public:
  explicit KnnMemory(const CostModelParams& p);

  /// The step of the released code at epoch `epoch`: stores x first when raw_cost > 0,
  /// then returns c^I = release_factor * release_decay^epoch * ci(x), where ci is
  /// release_kernel over the distances to the stored states once more than release_k are
  /// stored, else 0.
  double step(const Eigen::Ref<const Vec>& x, double raw_cost, double epoch);

  /// ci(x) against the current contents (0 while at most release_k states are stored).
  double kernel(const Eigen::Ref<const Vec>& x) const;

  /// Stored states.
  Index size() const { return static_cast<Index>(states_.size()); }

  /// The stored states in ring order and the ring position, exact.
  Json to_json() const;
  /// Restores what to_json wrote; throws InputError naming the field otherwise.
  void load_json(const Json& j, const std::string& where);

 private:
  CostModelParams params_;
  std::vector<Vec> states_;  // ring buffer
  std::size_t next_ = 0;     // ring position of the next write once full
  mutable std::vector<double> dist_;
};

/// The adaptive weight beta of the released code's cost advantage (docs/parity.md 7).
/// Run data: one per environment stream.
class AdaptiveBeta {
 public:
  explicit AdaptiveBeta(const CostModelParams& p) : beta_(p.beta_init), params_(p) {}

  /// Processes one path: costs c_t, intrinsic ci_t, values V_0..V_T (length T+1, V_T the
  /// bootstrap), discount gamma. Returns beta_t for t = 0..T-1 with
  /// delta_t = c_t + beta ci_t + gamma V_{t+1} - V_t and beta_t = beta - beta_lr delta_t / ci_t
  /// where ci_t != 0 (else beta); then beta <- m beta + (1 - m) mean(beta_t).
  Vec path(const Vec& c, const Vec& ci, const Vec& V, double gamma);

  /// The current beta.
  double beta() const { return beta_; }
  /// Sets beta (restoring a checkpoint).
  void set_beta(double beta) { beta_ = beta; }

 private:
  double beta_;
  CostModelParams params_;
};

/// sum_t gamma^t beta_t ci_t: one path's contribution to the release constraint offset.
double discounted_weighted_intrinsic(const Vec& beta_t, const Vec& ci, double gamma);

}  // namespace mice::cost
