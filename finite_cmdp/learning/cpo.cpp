#include "finite_cmdp/learning/cpo.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::cmdp {

const params::Table<TabularCpoParams>& cpo_table() {
  using P = TabularCpoParams;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("target_kl", &P::target_kl, "CPO trust-region size delta")
        .in(params::Range::above(0))
        .add("solver", &P::method, "CPO's exact problem-9 solver")
        .add("floor", &P::exploration_floor,
             "CPO exploration floor: act with (1 - floor) pi + floor / A")
        .in(params::Range::closed_open(0, 1));
    return t;
  }();
  return table;
}

void validate(const TabularCpoParams& p) {
  cpo_table().check(p, [](const std::string& key) { return "cpo." + key; });
}

CpoStep cpo_step(const Policy& pi_k, const CpoInputs& in, const TabularCpoParams& p) {
  validate(p);
  TrustRegionProblem problem;
  problem.pi_k = pi_k;
  problem.occupancy = in.occupancy;
  problem.objective = in.reward_adv;
  problem.constraint = in.cost_adv;
  problem.offset = in.cost_offset;
  problem.gamma = in.gamma;
  problem.threshold = in.threshold;
  problem.delta = p.target_kl;

  auto solve = [&](const TrustRegionProblem& q) {
    return p.method == TrustRegionMethod::Dual ? solve_trust_region_dual(q, p.solver)
                                               : solve_trust_region(q, p.solver);
  };

  // The recovery problem: the fastest decrease of the linearized cost, no cost constraint.
  auto recovery = [&] {
    TrustRegionProblem r = problem;
    r.objective = -in.cost_adv;
    r.constraint = RowMat::Zero(pi_k.rows(), pi_k.cols());
    r.offset = 0.0;
    r.threshold = 0.0;
    return solve(r);
  };

  // Pick the case, solve, and fall back to the recovery step if problem 9 failed.
  CpoStep step;
  TrustRegionResult result;
  if (trust_region_cost(problem, pi_k) <= in.threshold) {
    step.kind = CpoCase::Feasible;
    result = solve(problem);
  } else {
    const TrustRegionResult rec = recovery();
    if (trust_region_cost(problem, rec.pi) <= in.threshold) {
      step.kind = CpoCase::FeasibleRecovery;
      result = solve(problem);
      if (!result.feasible) result = rec;
    } else {
      step.kind = CpoCase::Infeasible;
      result = rec;
    }
  }
  // Certify a step of problem 9; above the gap threshold, take the best feasible answer
  // of the other solver and of pi_k itself (objective 0 up to rounding).
  if (step.kind != CpoCase::Infeasible && result.feasible) {
    // The dual solver's own multipliers first (one pass); the full search when that
    // bound is not tight enough.
    step.gap = std::isnan(result.nu) ? INFINITY
                                     : trust_region_dual_value(problem, result.nu, result.beta) -
                                           trust_region_objective(problem, result.pi);
    if (step.gap > kCertifiedStepGap) step.gap = certify_trust_region(problem, result.pi).gap;
    if (step.gap > kCertifiedStepGap) {
      step.fallback = true;
      // Both solvers re-check their answer (`feasible`, the solver's tolerance); pi_k is
      // checked with the same tolerance.
      const double tol = p.solver.feasibility_tolerance;
      const TrustRegionResult other = p.method == TrustRegionMethod::Dual
                                          ? solve_trust_region(problem, p.solver)
                                          : solve_trust_region_dual(problem, p.solver);
      if (other.feasible && other.objective > result.objective) result = other;
      const bool stay = trust_region_cost(problem, pi_k) <= in.threshold + tol &&
                        trust_region_kl(problem, pi_k) <= p.target_kl + tol;
      if (stay && trust_region_objective(problem, pi_k) > result.objective) {
        result.objective = trust_region_objective(problem, pi_k);
        result.pi = pi_k;
        result.status = "pi_k (certified better than the solvers' answers)";
      }
      step.gap = certify_trust_region(problem, result.pi).gap;
    }
  }
  step.linearized_cost = trust_region_cost(problem, result.pi);
  step.kl = trust_region_kl(problem, result.pi);
  step.pi =
      (1.0 - p.exploration_floor) * result.pi.array() + p.exploration_floor / double(pi_k.cols());
  const double tol = p.solver.feasibility_tolerance;
  step.feasible = step.linearized_cost <= in.threshold + tol && step.kl <= p.target_kl + tol;
  step.status = result.status;
  return step;
}

}  // namespace mice::cmdp
