// Trust Region Policy Optimization (Schulman et al. 2015) with a Lagrange multiplier, as
// OmniSafe's TRPOLag runs it (PKU-Alignment/omnisafe@15603dd7
// omnisafe/algorithms/on_policy/base/trpo.py, naive_lagrange/trpo_lag.py): once per epoch
// lambda from J_C, before the policy step; the natural-gradient step on the surrogate
// L(theta) = mean(ratio (A_r - lambda A_c) / (1 + lambda)) scaled to the trust region,
// theta_k + sqrt(2 delta / x^T H x) x with x = H^-1 grad L (TRPO eq. 14 with the quadratic
// model of the KL, appendix C); a backtracking line search that takes the first trial
// that does not lower L and keeps the mean KL <= delta (none: no step); then both critics.
#pragma once

#include <memory>

#include "deep/algos/common.hpp"
#include "deep/algos/multiplier.hpp"
#include "deep/algos/natural_gradient.hpp"

namespace mice::deep {

/// TRPO's settings. Defaults: OmniSafe's TRPOLag.yaml (PKU-Alignment/omnisafe@15603dd7
/// omnisafe/configs/on-policy/TRPOLag.yaml) and trpo.py.
struct TrpoParams {
  double target_kl = 0.01;         ///< delta (TRPOLag.yaml:40 target_kl)
  int cg_iters = 15;               ///< conjugate-gradient iterations (TRPOLag.yaml:80)
  double cg_damping = 0.1;         ///< H + damping I (TRPOLag.yaml:78)
  int line_search_steps = 15;      ///< trials (trpo.py _search_step_size total_steps=15)
  double line_search_decay = 0.8;  ///< step fraction factor per trial (trpo.py decay=0.8)
  int critic_iters = 10;           ///< critic passes per epoch (TRPOLag.yaml:36 update_iters)
  Index critic_batch = 128;        ///< critic minibatch (TRPOLag.yaml:38 batch_size)
  double max_grad_norm = 40.0;     ///< critic gradient clip (TRPOLag.yaml:54)
};

/// The algorithm; its state is the multiplier.
class Trpo final : public Algorithm {
 public:
  /// Throws InputError naming the setting out of range.
  Trpo(const TrpoParams& params, std::unique_ptr<Multiplier> multiplier);
  void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
              LogRow& row) override;
  Json state() const override;
  void load_state(const Json& j, const std::string& where) override;
  const TrpoParams& params() const { return params_; }

 private:
  TrpoParams params_;
  std::unique_ptr<Multiplier> multiplier_;
  NaturalGradient ng_;
  Vec adv_, g_, x_, hv_, step_, theta0_;
};

}  // namespace mice::deep
