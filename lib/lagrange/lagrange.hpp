// The Lagrange multiplier of PPO-Lag, TRPO-Lag and CUP as OmniSafe's Lagrange class keeps
// it (PKU-Alignment/omnisafe@15603dd7 omnisafe/common/lagrange.py): lambda is a parameter
// trained by Adam on the loss -lambda (J_C - d) once per epoch, before the policy update,
// and clamped to [0, upper bound] after each step. Gradient ascent on the Lagrangian's
// dual: d loss / d lambda = -(J_C - d), so lambda grows while J_C > d; Adam makes each
// step about lambda_lr in size whatever |J_C - d| is.
#pragma once

#include <limits>
#include <string>

#include "lib/json_io.hpp"
#include "lib/nn/adam.hpp"
#include "lib/params.hpp"

namespace mice::lagrange {

/// Settings. Defaults: OmniSafe's PPOLag.yaml / TRPOLag.yaml lagrange_cfgs.
struct LagrangeParams {
  /// lagrangian_multiplier_init (PPOLag.yaml:126, TRPOLag.yaml:132): lambda before the
  /// first update (negative values start at 0, as max(init, 0) in lagrange.py).
  double multiplier_init = 0.001;
  /// lambda_lr (PPOLag.yaml:128, TRPOLag.yaml:134): Adam's step size.
  double lambda_lr = 0.035;
  /// lagrangian_upper_bound: lambda's upper clamp; None in PPOLag.yaml and TRPOLag.yaml,
  /// here the largest double (keys take finite numbers only); 2.0 in CUP.yaml.
  double upper_bound = std::numeric_limits<double>::max();
};

/// The keys, named as OmniSafe's lagrange_cfgs (lagrangian_multiplier_init, lambda_lr,
/// lagrangian_upper_bound), with their ranges.
const params::Table<LagrangeParams>& lagrange_param_table();

/// The multiplier and its Adam state (torch.optim.Adam's defaults: betas 0.9 / 0.999,
/// eps 1e-8, no weight decay).
class Lagrange {
 public:
  /// Throws InputError naming the key of a setting outside its range.
  explicit Lagrange(const LagrangeParams& params = {});

  /// One Adam step on -lambda (J_C - d), then lambda clamped to [0, upper_bound].
  void update(double ep_cost, double cost_limit);

  double lambda() const { return lambda_[0]; }
  const LagrangeParams& params() const { return params_; }

  Json to_json() const;
  void load_json(const Json& j, const std::string& where);

 private:
  LagrangeParams params_;
  Vec lambda_, grad_;  // one entry each
  nn::Adam opt_;
};

}  // namespace mice::lagrange
