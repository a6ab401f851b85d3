// The constrained optimum max J_R(pi) s.t. J_C(pi) <= d (paper eq. 1).
#pragma once

#include <vector>

#include "finite_cmdp/evaluate.hpp"

namespace mice::cmdp {

/// The exact solution of the CMDP and its Lagrange multiplier.
struct ConstrainedOptimum {
  bool feasible = false;  ///< false when even min_pi J_C(pi) > d
  double J_R = 0.0;       ///< optimal value (exact evaluation of `policy`)
  double J_C = 0.0;       ///< its cost; equals d whenever lambda > 0
  double lambda = 0.0;    ///< lambda* >= 0, minimizer of the dual function
  double min_cost = 0.0;  ///< min_pi J_C(pi), the feasibility margin's reference
  Policy policy;          ///< optimal stationary policy (randomized in at most the mixed states)
  std::vector<Index> policy_low;   ///< deterministic policy with J_C > d (or the optimum)
  std::vector<Index> policy_high;  ///< deterministic policy with J_C <= d
  double weight_low = 0.0;         ///< occupancy weight theta of policy_low in the mixture
  int oracle_calls = 0;            ///< policy-iteration solves of max J_{R - lambda C}
  SolveReport report;              ///< evaluation of `policy`
};

/// Solves the CMDP through its Lagrangian dual g(lambda) = max_pi J_R - lambda (J_C - d),
/// a convex piecewise-linear function of one variable. Each oracle call is a policy
/// iteration on R - lambda C; the breakpoint lambda* is found by intersecting the
/// lines of the two supporting policies (finite, exact). The optimal policy mixes the
/// occupancy measures of the two policies so that J_C = d, and is returned as the
/// stationary policy pi(a|s) = q(s, a) / sum_a q(s, a).
ConstrainedOptimum constrained_optimum(const Cmdp& m, const SolveOptions& options = {});

}  // namespace mice::cmdp
