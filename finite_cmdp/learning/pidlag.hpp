// Tabular PID-Lagrangian (Stooke et al. 2020, as OmniSafe's CPPOPID does it) and
// MICE-PIDLag: the multiplier lambda from a PID controller on the estimated cost, and a
// natural policy-gradient step of the softmax policy on (A_R - lambda A_C) / (1 + lambda).
#pragma once

#include "finite_cmdp/model.hpp"
#include "lib/lagrange/pid_lagrange.hpp"

namespace mice::cmdp {

/// Parameters of the policy step.
struct TabularPidLagParams {
  /// The controller (lib/lagrange). Defaults: OmniSafe CPPOPID.
  lagrange::PidLagrangeParams pid;
  /// The step size eta of pi' ~ pi exp(eta A) is the largest in [0, max_step] whose average
  /// KL(pi' || pi) under the occupancy is <= target_kl (the role of PPO's KL early stop).
  /// OmniSafe CPPOPID.yaml target_kl: 0.02.
  double target_kl = 0.02;
  /// Largest step size eta. Default 1000 (large: the KL target decides), a project choice.
  double max_step = 1000.0;
};

/// The keys target_kl, max_step and the controller's (lagrange::param_table) with their
/// ranges.
const params::Table<TabularPidLagParams>& pidlag_table();

/// Checks the parameters; throws InputError naming the field ("pidlag.target_kl: ...").
void validate(const TabularPidLagParams& p);

/// The natural policy gradient step of a tabular softmax policy (Kakade 2001; for softmax
/// it is the multiplicative update pi'(a|s) ~ pi(a|s) exp(eta adv(s, a))), with eta set by
/// bisection as TabularPidLagParams says. `kl`, when not null, receives the average KL reached.
Policy softmax_npg_step(const Policy& pi, const Vec& occupancy, const RowMat& adv,
                        const TabularPidLagParams& p, double* kl = nullptr);

}  // namespace mice::cmdp
