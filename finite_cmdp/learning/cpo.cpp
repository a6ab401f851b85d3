#include "finite_cmdp/learning/cpo.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::cmdp {

void validate(const TabularCpoParams& p) {
  if (!(p.target_kl > 0.0) || !std::isfinite(p.target_kl))
    throw InputError("cpo.target_kl", "must be finite and > 0");
  if (!(p.exploration_floor >= 0.0 && p.exploration_floor < 1.0))
    throw InputError("cpo.exploration_floor", "must be in [0, 1)");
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
