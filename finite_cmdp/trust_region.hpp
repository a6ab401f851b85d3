// Problem 9 of the paper solved exactly in the tabular policy space (NLopt SLSQP):
// one probability simplex per state, a linear objective, a linear cost constraint
// and the average KL trust region. Shared with the tabular CPO (finite_cmdp/learning).
#pragma once

#include <cmath>
#include <string>

#include "finite_cmdp/model.hpp"

namespace mice::cmdp {

/// max_pi  sum_s d(s) sum_a pi(a|s) objective(s, a)
/// s.t.    offset + 1/(1-gamma) sum_s d(s) sum_a pi(a|s) constraint(s, a) <= threshold
///         sum_s d(s) KL(pi || pi_k)[s] <= delta,   pi(.|s) on the simplex.
/// For MICE (eq. 9): d = d^{pi_k}, objective = A_R^{pi_k}, constraint = A^EI(.|pi_k),
/// offset = J_C(pi_k), threshold = d. For CPO: constraint = A_C^{pi_k}.
struct TrustRegionProblem {
  Policy pi_k;           ///< the current policy pi_k
  Vec occupancy;         ///< d(s), usually d^{pi_k}
  RowMat objective;      ///< S x A objective coefficients
  RowMat constraint;     ///< S x A constraint coefficients
  double offset = 0.0;   ///< constant term of the constraint
  double gamma = 0.9;    ///< discount in the 1/(1-gamma) factor
  double threshold = 0;  ///< right side of the cost constraint
  double delta = 0.01;   ///< trust-region size (CPO's default 0.01)
};

/// Solver settings.
struct TrustRegionParams {
  double xtol = 1e-12;                   ///< NLopt relative x tolerance
  int max_evaluations = 5000;            ///< NLopt evaluation limit
  double feasibility_tolerance = 1e-12;  ///< allowed excess of a constraint after the re-check
  Policy start;  ///< SLSQP's starting point (empty: pi_k); restarts of a fallback
};

/// The solver's answer, re-checked exactly after NLopt returns.
struct TrustRegionResult {
  Policy pi;               ///< the returned policy (rows on the simplex)
  double objective = 0.0;  ///< objective value
  double cost = 0.0;       ///< left side of the cost constraint
  double kl = 0.0;         ///< average KL(pi || pi_k) under d
  bool feasible = false;   ///< both constraints hold within feasibility_tolerance
  std::string status;      ///< NLopt's result, or why the answer was pulled back
  /// The multipliers whose Lagrangian maximizer the dual solver returned (NaN from SLSQP
  /// and from the dual's infeasible case): trust_region_dual_value at them bounds the
  /// optimum, a certificate in one pass over the states.
  double nu = NAN, beta = NAN;
};

/// Left side of the cost constraint for `pi`.
double trust_region_cost(const TrustRegionProblem& p, const Policy& pi);
/// Average KL(pi || pi_k) under the occupancy: states with d(s) = 0 add nothing, each
/// state's KL is at least 0.
double trust_region_kl(const TrustRegionProblem& p, const Policy& pi);
/// The objective sum_s d(s) sum_a pi(a|s) objective(s, a).
double trust_region_objective(const TrustRegionProblem& p, const Policy& pi);

/// Solves the problem from pi_k with SLSQP; then projects rows onto the simplex,
/// re-checks both constraints exactly and, if one is exceeded, pulls the answer back
/// towards pi_k (bisection on the mixture weight) while pi_k itself is feasible.
TrustRegionResult solve_trust_region(const TrustRegionProblem& p,
                                     const TrustRegionParams& params = {});

/// The same problem solved through its two-multiplier dual, much faster than SLSQP for
/// many states (microseconds to milliseconds; used by the tabular CPO's iterations). For
/// multipliers nu >= 0 (cost) and beta > 0 (KL) the maximizer of the Lagrangian is, in
/// every state with d(s) > 0, pi(a|s) ~ pi_k(a|s) exp((objective - nu constraint /
/// (1-gamma)) / beta) (pi_k elsewhere). beta is found by bisection so that the KL equals
/// delta (or beta -> 0, the greedy policy, when that is inside the region), nu by bisection
/// so that the cost constraint holds with equality (nu = 0 when it holds already). Both
/// bisections keep the feasible side, so the answer meets both constraints up to rounding
/// whenever the problem is feasible; when it is not, the answer is the trust-region policy
/// of least linearized cost (nu -> infinity) and `feasible` is false. `xtol` and
/// `max_evaluations` are not used.
TrustRegionResult solve_trust_region_dual(const TrustRegionProblem& p,
                                          const TrustRegionParams& params = {});

/// A certificate of optimality for a feasible answer `pi`. The Lagrangian dual of the
/// problem,
///   D(nu, beta) = sum_s d(s) beta log sum_a pi_k(a|s) exp((objective - nu constraint /
///                 (1-gamma))(s, a) / beta) + beta delta + nu (threshold - offset),
/// bounds the optimum from above for every nu >= 0, beta > 0 (weak duality; beta -> 0
/// gives the max over pi_k's support). Its minimum over (nu, beta), found by nested
/// golden-section searches (D is jointly convex), minus the objective of `pi` is the
/// duality gap: >= 0 up to rounding, and a gap of g proves `pi` within g of the optimum.
struct TrustRegionCertificate {
  double dual_bound = INFINITY;  ///< min D(nu, beta) found
  double nu = 0.0, beta = 0.0;   ///< where
  double gap = INFINITY;         ///< dual_bound - objective(pi)
  /// max over states with d(s) > 0 and actions of |pi - pi_{nu,beta}|, pi_{nu,beta} the
  /// maximizer of the Lagrangian (the KKT stationarity residual of `pi`).
  double kkt_residual = INFINITY;
};

/// D(nu, beta) of the certificate below at one point (nu >= 0, beta >= 0; beta = 0 the
/// max over pi_k's support): an upper bound on the optimum by weak duality.
double trust_region_dual_value(const TrustRegionProblem& p, double nu, double beta);

/// The certificate of `pi` (which should be feasible; the gap is meaningless otherwise).
TrustRegionCertificate certify_trust_region(const TrustRegionProblem& p, const Policy& pi);

/// A lower bound on the cost constraint's left side over the trust region,
/// offset + max_{beta > 0} [-sum_s d(s) beta log sum_a pi_k exp(-constraint / ((1-gamma)
/// beta)) - beta delta] (the dual of least linearized cost): when it exceeds the
/// threshold, no policy meets both constraints (a certificate of infeasibility).
double trust_region_cost_lower_bound(const TrustRegionProblem& p);

/// The least-cost policy of the trust region shrunk to size fraction x delta: pi_k tilted
/// against the cost constraint, pi ~ pi_k exp(-constraint / ((1-gamma) beta)), with the
/// smallest beta whose mean KL is <= fraction x delta. Strictly inside both constraints
/// (fraction < 1) whenever the shrunk region holds a policy with cost below the threshold
/// (a point to pull boundary answers towards, proofs_check/certify.cpp).
Policy trust_region_interior_point(const TrustRegionProblem& p, double fraction);

}  // namespace mice::cmdp
