// Tabular CPO (Achiam et al. 2017) and MICE-CPO (paper eq. 9): one step of problem 9,
// solved exactly in the space of tabular policies by solve_trust_region, with CPO's
// recovery step when no policy of the trust region meets the linearized constraint.
#pragma once

#include <array>
#include <string>

#include "finite_cmdp/trust_region.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// Which exact solver of problem 9 the step uses (finite_cmdp/trust_region.hpp).
enum class TrustRegionMethod {
  Dual,   ///< solve_trust_region_dual: the two-multiplier dual, fast
  Slsqp,  ///< solve_trust_region: NLopt SLSQP (0.5 s per solve on the 7x5 grid)
};
/// Names of TrustRegionMethod's values (lib/params.hpp).
constexpr std::array<EnumName<TrustRegionMethod>, 2> enum_names(TrustRegionMethod) {
  return {{
      {TrustRegionMethod::Dual, "dual"},
      {TrustRegionMethod::Slsqp, "slsqp"},
  }};
}

/// Parameters of the CPO step.
struct TabularCpoParams {
  /// Trust-region size delta of eq. 9 (average KL under the occupancy). OmniSafe
  /// CPO.yaml target_kl: 0.01.
  double target_kl = 0.01;
  /// Solver of problem 9. Default dual: the same optimum as SLSQP (tests/tabular checks
  /// both against each other) about a hundred times faster on the teaching grid.
  TrustRegionMethod method = TrustRegionMethod::Dual;
  /// Exploration floor: the policy that acts next is (1 - floor) pi_{k+1} + floor / A.
  /// The average-KL trust region lets rarely visited states turn deterministic, and a
  /// deterministic state's sampled advantages are all zero, so it would never change
  /// again. Default 0.01, a project choice (0 gives the plain step).
  double exploration_floor = 0.01;
  /// Settings of the exact solver. Defaults: those of TrustRegionParams.
  TrustRegionParams solver;
};

/// The keys target_kl, solver and floor with their ranges.
const params::Table<TabularCpoParams>& cpo_table();

/// Checks the parameters; throws InputError naming the field ("cpo.target_kl: ...").
void validate(const TabularCpoParams& p);

/// Which problem the step solved (CPO's cases, read in the policy space).
enum class CpoCase {
  Feasible,          ///< pi_k meets the linearized constraint: problem 9 solved from it
  FeasibleRecovery,  ///< pi_k does not, some policy of the trust region does: problem 9
  Infeasible,        ///< no policy of the trust region does: minimize the cost in it
};
/// Names of CpoCase's values (lib/params.hpp).
constexpr std::array<EnumName<CpoCase>, 3> enum_names(CpoCase) {
  return {{
      {CpoCase::Feasible, "feasible"},
      {CpoCase::FeasibleRecovery, "feasible-recovery"},
      {CpoCase::Infeasible, "infeasible"},
  }};
}

/// The inputs of one step, all estimated from the current policy's samples.
struct CpoInputs {
  Vec occupancy;           ///< d(s) of eq. 9
  RowMat reward_adv;       ///< A_R^{pi_k}(s, a)
  RowMat cost_adv;         ///< A_C^{pi_k} (CPO) or A^EI(. | pi_k) (MICE-CPO)
  double cost_offset = 0;  ///< J_C(pi_k)
  double gamma = 0.9;      ///< discount of the 1/(1-gamma) factor
  double threshold = 0;    ///< d
};

/// The step's answer.
struct CpoStep {
  Policy pi;                         ///< pi_{k+1} after the exploration floor
  CpoCase kind = CpoCase::Feasible;  ///< which problem was solved
  double linearized_cost = 0.0;      ///< left side of the cost constraint at pi_{k+1}
  double kl = 0.0;                   ///< average KL(pi_{k+1} || pi_k) under d, before the floor
  bool feasible = false;             ///< pi_{k+1} meets both constraints of problem 9 (re-checked)
  std::string status;                ///< the solver's status
  /// Problem 9's duality gap at the answer (certify_trust_region; infinite for CPO's
  /// recovery step, which solves another problem).
  double gap = INFINITY;
  /// The solver's answer had a gap above kCertifiedStepGap, and the step is the best
  /// feasible one of the dual, SLSQP and pi_k itself instead.
  bool fallback = false;
};

/// The duality gap above which a step of problem 9 is not taken as optimal (1e-8, the
/// threshold of `mice prove`'s problem-9 certificate).
inline constexpr double kCertifiedStepGap = 1e-8;

/// One CPO step from pi_k (the floor applied after the solve). Infeasible case: max_pi -sum_s d(s)
/// sum_a pi cost_adv in the trust region (fastest linearized cost decrease, CPO's recovery).
/// A step of problem 9 is certified by its Lagrange dual bound; when the gap exceeds
/// kCertifiedStepGap the step takes the best feasible answer of both solvers and of
/// pi_k itself (the dual solver returns only tilted policies, so it cannot stay put
/// where staying is optimal) and says so in `fallback`.
CpoStep cpo_step(const Policy& pi_k, const CpoInputs& in, const TabularCpoParams& p);

}  // namespace mice::cmdp
