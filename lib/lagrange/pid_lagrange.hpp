// The PID Lagrange multiplier of Stooke et al. (2020) as OmniSafe's PIDLagrangian
// computes it (docs/parity.md 3.2), updated once per epoch (or iteration) from
// J_C. Shared by the deep PIDLag and the tabular PIDLag teaching runs.
#pragma once

#include <deque>
#include <string>

#include "lib/json_io.hpp"
#include "lib/params.hpp"

namespace mice::lagrange {

/// Gains and filters. Defaults: OmniSafe's CPPOPID.yaml lagrange_cfgs (docs/parity.md 3.1).
struct PidLagrangeParams {
  double kp = 0.1;                  ///< pid_kp
  double ki = 0.01;                 ///< pid_ki
  double kd = 0.01;                 ///< pid_kd
  int d_delay = 10;                 ///< pid_d_delay: the D term compares with this many updates ago
  double delta_p_ema_alpha = 0.95;  ///< pid_delta_p_ema_alpha (EMA of the error)
  double delta_d_ema_alpha = 0.95;  ///< pid_delta_d_ema_alpha (EMA of the cost)
  bool sum_norm = true;             ///< sum_norm (the advantage mix always divides by 1 + lambda)
  bool diff_norm = false;           ///< diff_norm: I term and lambda clipped to [0, 1]
  double penalty_max = 100.0;       ///< cap on lambda when neither norm is set
  double multiplier_init = 0.001;   ///< lagrangian_multiplier_init: initial I term
};

/// The keys of the controller, named as OmniSafe's lagrange_cfgs (pid_kp, ...), with their
/// ranges; the deep configuration embeds it, the tabular trainer takes kp, ki, kd from it.
const params::Table<PidLagrangeParams>& param_table();

/// The controller's state. lambda() is 0 until the first update.
class PidLagrange {
 public:
  /// Throws InputError naming the key of a setting outside its range (param_table).
  explicit PidLagrange(const PidLagrangeParams& params = {});

  /// One update with the epoch's J_C and the limit d (docs/parity.md 3.2 steps 1-6).
  void update(double ep_cost, double cost_limit);

  double lambda() const { return lambda_; }
  double i_term() const { return i_; }
  double delta_p() const { return delta_p_; }
  double cost_d() const { return cost_d_; }
  const PidLagrangeParams& params() const { return params_; }

  Json to_json() const;
  void load_json(const Json& j, const std::string& where);

 private:
  PidLagrangeParams params_;
  double i_ = 0.0, delta_p_ = 0.0, cost_d_ = 0.0, lambda_ = 0.0;
  std::deque<double> cost_ds_;
};

}  // namespace mice::lagrange
