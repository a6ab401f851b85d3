// Diagonal Gaussian policy: mean = MLP(obs), state-independent log-std, everything in
// one flat parameter vector, with the exact Fisher-vector product of the mean KL.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/params.hpp"
#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::deep {

using nn::BatchRef;
using nn::ConstBatchRef;
using nn::ConstVecRef;
using nn::VecRef;

/// How the per-sample KL combines the action dimensions.
enum class KlReduction {
  /// Mean over action dimensions: OmniSafe's torch Normal(...) KL followed by .mean()
  /// over batch and action dims (docs/parity.md 2.2 step 3 and 9).
  kMeanOverActions,
  /// Sum over action dimensions: the KL of the joint diagonal Gaussian.
  kSumOverActions,
};
/// Names of KlReduction's values (lib/params.hpp).
constexpr std::array<EnumName<KlReduction>, 2> enum_names(KlReduction) {
  return {{
      {KlReduction::kMeanOverActions, "mean_over_actions"},
      {KlReduction::kSumOverActions, "sum_over_actions"},
  }};
}

/// The policy's architecture and initial values.
struct GaussianPolicyParams {
  std::vector<Index> hidden = {64, 64};                      ///< table 1: 2 hidden layers of 64
  nn::Activation activation = nn::Activation::kTanh;         ///< table 1: tanh (identity output)
  double init_log_std = 0.0;                                 ///< docs/parity.md 1.3: log_std 0
  nn::InitParams init = {};                                  ///< docs/parity.md 1.3: torch init
  KlReduction kl_reduction = KlReduction::kMeanOverActions;  ///< docs/parity.md 2.2: mean
};

/// Buffers for one policy and batches of up to max_batch() observations.
class PolicyWorkspace {
 public:
  PolicyWorkspace() = default;
  /// Sizes every buffer; see GaussianPolicy::workspace.
  PolicyWorkspace(const nn::Mlp& mlp, Index max_batch,
                  nn::Precision precision = nn::Precision::kDouble);
  Index max_batch() const { return mlp_.max_batch(); }
  /// Means of the last evaluated batch (batch x act_dim).
  ConstBatchRef mean() const { return mlp_.output(); }

 private:
  friend class GaussianPolicy;
  nn::MlpWorkspace mlp_;
  RowMat z_;      // standardized residuals or mean differences (batch x act_dim)
  RowMat dmean_;  // gradient with respect to the means (batch x act_dim)
  Vec inv_std_;   // 1 / sigma (act_dim)
};

/// pi(a|s) = N(mu_theta(s), diag(exp(2 log_std))). The flat parameter vector params()
/// holds the MLP's parameters (first mlp().num_params() entries, PyTorch order) and then
/// log_std (act_dim entries). Log-probabilities sum over action dimensions (docs/parity.md 1.3).
///
/// The batched calls evaluate the mean into the workspace; the *_backward calls and
/// fisher_vector_product use what the previous call on the same workspace left there,
/// so call them with the same observations and unchanged parameters.
class GaussianPolicy {
 public:
  GaussianPolicy() = default;
  /// Zero parameters, log_std = params.init_log_std; call init for random weights.
  GaussianPolicy(Index obs_dim, Index act_dim, const GaussianPolicyParams& params = {});

  /// Draws the MLP's weights from `rng` and resets log_std to its initial value.
  void init(Rng& rng);

  const nn::Mlp& mlp() const { return mlp_; }
  Index obs_dim() const { return mlp_.input_dim(); }
  Index act_dim() const { return mlp_.output_dim(); }
  /// Length of params(): MLP parameters plus act_dim log-stds.
  Index num_params() const { return params_.size(); }
  KlReduction kl_reduction() const { return kl_reduction_; }

  /// The flat parameter vector (CPO's conjugate gradient and line search act on it).
  Vec& params() { return params_; }
  const Vec& params() const { return params_; }
  /// The log-std segment of params().
  Eigen::VectorBlock<const Vec> log_std() const { return params_.tail(act_dim()); }

  /// Precision of the MLP's passes on workspaces made from now on (nn::Precision; not
  /// part of to_json: the run's configuration sets it).
  nn::Precision precision() const { return precision_; }
  void set_precision(nn::Precision p) { precision_ = p; }

  /// Buffers for batches of up to `max_batch` observations, in precision().
  PolicyWorkspace workspace(Index max_batch) const {
    return PolicyWorkspace(mlp_, max_batch, precision_);
  }

  /// Deterministic action: the means mu(obs) (batch x act_dim, a view into ws).
  ConstBatchRef mean(const ConstBatchRef& obs, PolicyWorkspace& ws) const;

  /// Draws actions mu + sigma * eps, eps ~ N(0, I) from `rng` (row by row), into
  /// `actions` (batch x act_dim). Same rng state, same actions.
  void sample(const ConstBatchRef& obs, Rng& rng, PolicyWorkspace& ws, BatchRef actions) const;
  /// Row i drawn from its own engine rngs[i] (one stream per environment, so a row's
  /// action does not depend on how the batch is split), and log pi(a_i|s_i) into
  /// `log_probs` from the same forward pass (the values log_prob returns for these rows).
  void sample(const ConstBatchRef& obs, std::span<Rng> rngs, PolicyWorkspace& ws, BatchRef actions,
              VecRef log_probs) const;

  /// log pi(a_i|s_i) for every row into `out` (batch long).
  void log_prob(const ConstBatchRef& obs, const ConstBatchRef& actions, PolicyWorkspace& ws,
                VecRef out) const;

  /// After log_prob: adds d(sum_i w_i log pi(a_i|s_i))/dtheta to `grad` (num_params()).
  void log_prob_backward(const ConstBatchRef& actions, const ConstVecRef& weights,
                         PolicyWorkspace& ws, VecRef grad) const;

  /// Entropy of pi(.|s) (the same for every s): sum_j (1/2 log(2 pi e) + log_std_j).
  double entropy() const;
  /// Adds weight * d(entropy)/dtheta to `grad` (only the log-std entries are nonzero).
  void entropy_backward(double weight, VecRef grad) const;

  /// KL(old || new) per sample into `per_sample`, where new is this policy and old has
  /// means `old_mean` (batch x act_dim) and log-std `old_log_std`; returns the batch mean.
  double kl(const ConstBatchRef& obs, const ConstBatchRef& old_mean, const ConstVecRef& old_log_std,
            PolicyWorkspace& ws, VecRef per_sample) const;

  /// After kl: adds the gradient of the mean KL (with respect to this policy's
  /// parameters) to `grad`.
  void kl_backward(const ConstBatchRef& old_mean, const ConstVecRef& old_log_std,
                   PolicyWorkspace& ws, VecRef grad) const;

  /// KL(new || ref) per sample into `per_sample`, the reverse of kl(): new is this policy,
  /// ref has means `ref_mean` and log-std `ref_log_std` (CUP's projection, eq. 10 of Yang
  /// et al. 2022, with OmniSafe's KL(pi_theta || pi')); returns the batch mean. Per
  /// dimension log(s_ref/s_new) + (s_new^2 + (mu_new - mu_ref)^2) / (2 s_ref^2) - 1/2.
  double reverse_kl(const ConstBatchRef& obs, const ConstBatchRef& ref_mean,
                    const ConstVecRef& ref_log_std, PolicyWorkspace& ws, VecRef per_sample) const;
  /// After reverse_kl: adds weight x the gradient of its per-sample sum to `grad` (weight
  /// 1 / N gives the gradient of the mean).
  void reverse_kl_backward(const ConstBatchRef& ref_mean, const ConstVecRef& ref_log_std,
                           double weight, PolicyWorkspace& ws, VecRef grad) const;

  /// out = F v: the Hessian of the mean KL(pi_params || pi_theta) at theta = params(),
  /// exactly (F = J_mu^T diag(1/sigma^2) J_mu / (N s) for the MLP part and 2/s for each
  /// log-std, s = act_dim for kMeanOverActions, 1 otherwise). One jvp and one backward
  /// pass; no matrix is formed. Damping is the caller's.
  ///
  /// With total_rows = N > 0, `obs` is a block of a batch of N rows and out receives
  /// this block's share: the sum over its rows of the per-sample terms divided by N
  /// (the log-std part scaled by rows / N). The shares of the blocks of a batch add up
  /// to the batch's F v.
  ///
  /// With reuse_forward, ws must hold the forward pass of exactly these rows at the
  /// current parameters (from mean, log_prob, kl or an earlier product with the same
  /// rows and parameters); only the tangent is computed (Mlp::tangent). Same result.
  void fisher_vector_product(const ConstBatchRef& obs, const ConstVecRef& v, PolicyWorkspace& ws,
                             VecRef out, Index total_rows = 0, bool reuse_forward = false) const;

  /// Architecture, parameters and KL reduction (exact doubles).
  Json to_json() const;
  /// Reads what to_json wrote; throws InputError naming the bad field under `where`.
  static GaussianPolicy from_json(const Json& j, const std::string& where);

 private:
  Eigen::VectorBlock<const Vec> mlp_params() const { return params_.head(mlp_.num_params()); }
  void set_inv_std(PolicyWorkspace& ws) const;
  // log pi(a | s) of `actions` from the means and 1/sigma already in ws.
  void log_prob_from_mean(const ConstBatchRef& actions, PolicyWorkspace& ws, VecRef out) const;
  double kl_scale() const;

  nn::Mlp mlp_;
  Vec params_;
  double init_log_std_ = 0.0;
  nn::InitParams init_;
  KlReduction kl_reduction_ = KlReduction::kMeanOverActions;
  nn::Precision precision_ = nn::Precision::kDouble;
};

}  // namespace mice::deep
