// Adam (as torch.optim.Adam without weight decay) and global-norm gradient clipping.
#pragma once

#include <string>

#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/types.hpp"

namespace mice::nn {

/// Adam's settings. Defaults: lr from the paper's table 1 (actor and critic 3e-4),
/// betas and eps as PyTorch's (and so OmniSafe's) defaults.
struct AdamParams {
  double lr = 3e-4;      ///< step size (table 1; OmniSafe's CPO.yaml uses 1e-3 for critics)
  double beta1 = 0.9;    ///< decay of the first moment (PyTorch default)
  double beta2 = 0.999;  ///< decay of the second moment (PyTorch default)
  double eps = 1e-8;     ///< added to sqrt(v_hat) (PyTorch default)
};

/// Adam over one flat parameter vector. The update at step t is PyTorch's:
/// m = b1 m + (1-b1) g, v = b2 v + (1-b2) g^2,
/// theta -= lr / (1-b1^t) * m / (sqrt(v) / sqrt(1-b2^t) + eps).
class Adam {
 public:
  Adam() = default;
  /// Zero moments for `num_params` parameters; validates the settings (InputError).
  Adam(Index num_params, const AdamParams& params = {});

  /// One step on `theta` with gradient `grad` (both num_params() long).
  void step(VecRef theta, const ConstVecRef& grad);

  const AdamParams& params() const { return params_; }
  /// Changes the step size (e.g. for a linear learning-rate decay).
  void set_lr(double lr);
  Index num_params() const { return m_.size(); }
  /// Steps taken so far.
  Index steps() const { return t_; }
  const Vec& first_moment() const { return m_; }
  const Vec& second_moment() const { return v_; }

  /// Settings, step count and both moments (exact doubles).
  Json to_json() const;
  /// Reads what to_json wrote; throws InputError naming the bad field under `where`.
  static Adam from_json(const Json& j, const std::string& where);

 private:
  AdamParams params_;
  Index t_ = 0;
  Vec m_, v_;
};

/// Scales `grad` in place so that its L2 norm is at most `max_norm`, as
/// torch.nn.utils.clip_grad_norm_ over all parameters together (scale
/// max_norm / (norm + 1e-6) when that is below 1). Returns the norm before clipping.
double clip_grad_norm(VecRef grad, double max_norm);

}  // namespace mice::nn
