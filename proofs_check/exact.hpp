// The exact quantities every statement is built from, computed once per instance.
#pragma once

#include "finite_cmdp/evaluate.hpp"
#include "proofs_check/instance.hpp"

namespace mice::proofs {

/// Exact solution of one instance: both policies evaluated, the values of c^I and
/// c^E + c^I, and the extrinsic-intrinsic advantage of pi (paper eq. 19).
struct Exact {
  cmdp::Evaluation pi;    ///< evaluate(model, pi)
  cmdp::Evaluation next;  ///< evaluate(model, pi')
  Vec VI_pi, VI_next;     ///< values of the stage cost c^I under pi and pi'
  Vec VEI_pi, VEI_next;   ///< values of c^E + c^I under pi and pi'
  RowMat A_EI;            ///< A^EI(s, a | pi) = c^E + c^I + gamma E[V_C^pi(s')] - V_C^pi(s)
  /// E_{tau | pi'}[sum_t gamma^t A^EI(s_t, a_t | pi)] = rho^T (I - gamma P_pi')^{-1} (pi' . A^EI),
  /// a value of pi' (its own solve, not built from the occupancy).
  double ei_trajectory = 0.0;
  double residual = 0.0;   ///< worst relative residual of every solve above
  double magnitude = 1.0;  ///< max(1, |costs|, |rewards|, |c^I|) / (1 - gamma): the value scale
};

/// Solves everything in Exact; throws NumericalError when a solve misses 1e-10.
Exact solve_exact(const Instance& x);

/// The tolerance of a comparison of exact values: the solve error bound
/// ||x - x*||_inf <= residual * scale / (1 - gamma) (||(I - gamma P)^{-1}||_inf = 1/(1-gamma))
/// plus the rounding of sums over the S states, with a safety factor of 16.
double tolerance(const Exact& e, double gamma, Index states);

/// Tolerance of quantities built from an occupancy measure: the transposed solve gives
/// ||d - d*||_1 <= S * residual / (1 - gamma), multiplied by stage values up to twice the
/// value scale and the 1/(1 - gamma) in front of the expectations.
double occupancy_tolerance(const Instance& x, const Exact& e);

/// The tolerance of a bound on an update of problem 9 (theorem 2's forms, eq. 70): the
/// occupancy tolerance plus the feasibility tolerance of problem 9's solver. One rule for
/// `mice prove` and `mice bound`, so the two give the same verdict on the same update.
double update_tolerance(const Instance& x, const Exact& e);

/// Total variation D_TV(p || q)[s] = (1/2) sum_a |p(a|s) - q(a|s)|, one per state.
Vec total_variation(const cmdp::Policy& p, const cmdp::Policy& q);

/// KL(p || q)[s] = sum_a p log(p / q), one per state (0 log 0 = 0; +inf where q = 0 < p),
/// never below 0 (Gibbs' inequality; a sum of rounded logs can be -1e-18 otherwise).
Vec kl_divergence(const cmdp::Policy& p, const cmdp::Policy& q);

/// The mean sum_s d(s) kl(s) over the states with d(s) > 0: a state the occupancy never
/// visits contributes 0 even where its KL is infinite (0 x inf is not NaN here).
double mean_over_occupancy(const Vec& d, const Vec& kl);

}  // namespace mice::proofs
