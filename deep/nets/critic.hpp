// Value critic V(s) = MLP(obs) -> scalar, trained on mean squared error with
// OmniSafe's L2 penalty on all parameters.
#pragma once

#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// The critic's architecture and loss. Used for the reward and for the cost critic.
struct CriticParams {
  std::vector<Index> hidden = {64, 64};               ///< table 1 / docs/parity.md 1.3: 2 x 64
  nn::Activation activation = nn::Activation::kTanh;  ///< table 1 / docs/parity.md 1.3: tanh
  nn::InitParams init = {};                           ///< docs/parity.md 1.3: PyTorch default init
  /// Coefficient of sum(theta^2) added to the loss: OmniSafe's critic_norm_coef with
  /// use_critic_norm True (docs/parity.md 1.5; table 1 "normalization coefficient" 1e-3).
  double weight_decay = 1e-3;
};

/// Buffers for one critic and batches of up to max_batch() observations.
class CriticWorkspace {
 public:
  CriticWorkspace() = default;
  CriticWorkspace(const nn::Mlp& mlp, Index max_batch,
                  nn::Precision precision = nn::Precision::kDouble);
  Index max_batch() const { return mlp_.max_batch(); }

 private:
  friend class Critic;
  nn::MlpWorkspace mlp_;
  RowMat dvalue_;  // dL/dV (batch x 1)
};

/// A state-value critic. Owns its flat parameter vector and a gradient of the same length,
/// for Adam and gradient clipping.
class Critic {
 public:
  Critic() = default;
  /// Zero parameters; call init for random weights.
  Critic(Index obs_dim, const CriticParams& params = {});

  /// Draws the weights from `rng`.
  void init(Rng& rng);

  const nn::Mlp& mlp() const { return mlp_; }
  Index obs_dim() const { return mlp_.input_dim(); }
  Index num_params() const { return params_.size(); }
  double weight_decay() const { return weight_decay_; }

  Vec& params() { return params_; }
  const Vec& params() const { return params_; }
  Vec& grad() { return grad_; }
  const Vec& grad() const { return grad_; }
  void zero_grad() { grad_.setZero(); }

  /// Precision of the passes on workspaces made from now on (nn::Precision; not part of
  /// to_json: the run's configuration sets it).
  nn::Precision precision() const { return precision_; }
  void set_precision(nn::Precision p) { precision_ = p; }

  /// Buffers for batches of up to `max_batch` observations, in precision().
  CriticWorkspace workspace(Index max_batch) const {
    return CriticWorkspace(mlp_, max_batch, precision_);
  }

  /// V(s_i) for every row (a view into ws, batch long).
  Eigen::Map<const Vec> values(const nn::ConstBatchRef& obs, CriticWorkspace& ws) const;

  /// mean_i (V(s_i) - target_i)^2 + weight_decay * sum(theta^2).
  double loss(const nn::ConstBatchRef& obs, const nn::ConstVecRef& targets,
              CriticWorkspace& ws) const;

  /// The same loss; also adds its gradient to grad().
  double loss_backward(const nn::ConstBatchRef& obs, const nn::ConstVecRef& targets,
                       CriticWorkspace& ws);

  /// Architecture, parameters and weight decay (exact doubles).
  Json to_json() const;
  /// Reads what to_json wrote; throws InputError naming the bad field under `where`.
  static Critic from_json(const Json& j, const std::string& where);

 private:
  nn::Mlp mlp_;
  Vec params_, grad_;
  nn::InitParams init_;
  double weight_decay_ = 1e-3;
  nn::Precision precision_ = nn::Precision::kDouble;
};

}  // namespace mice::deep
