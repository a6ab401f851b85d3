#include "finite_cmdp/constrained.hpp"

#include <cmath>

#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

// A deterministic policy with its exact returns: one line of the dual function.
struct Vertex {
  std::vector<Index> actions;
  double J_R = 0.0, J_C = 0.0;
  Vec occupancy;
  // Lagrangian J_R - lambda (J_C - d) of this policy.
  double lagrangian(double lambda, double d) const { return J_R - lambda * (J_C - d); }
};

// Oracle: the policy maximizing R - lambda C, warm-started from `start`.
Vertex oracle(const Cmdp& m, double lambda, const std::vector<Index>* start,
              const SolveOptions& options, int& calls) {
  ++calls;
  const RowMat stage = m.R - lambda * m.C;
  Vertex v;
  v.actions = policy_iteration(m, stage, Sense::Maximize, options, start).actions;
  const Evaluation e = evaluate(m, deterministic_policy(m, v.actions), options);
  v.J_R = e.J_R;
  v.J_C = e.J_C;
  v.occupancy = e.occupancy;
  return v;
}

}  // namespace

ConstrainedOptimum constrained_optimum(const Cmdp& m, const SolveOptions& options) {
  ConstrainedOptimum out;
  const double d = m.threshold;
  const double cost_scale = std::max(1.0, m.C.cwiseAbs().maxCoeff() / (1.0 - m.gamma));
  const double reward_scale = std::max(1.0, m.R.cwiseAbs().maxCoeff() / (1.0 - m.gamma));
  const double cost_tol = 1e-9 * cost_scale;

  // Feasibility: the least achievable cost.
  const OptimalSolution least = min_cost(m, options);
  out.min_cost = m.rho.dot(least.V);
  if (out.min_cost > d + cost_tol) {
    out.feasible = false;
    out.policy = deterministic_policy(m, least.actions);
    out.J_C = out.min_cost;
    out.J_R = evaluate(m, out.policy, options).J_R;
    return out;
  }
  out.feasible = true;

  // lambda = 0: the unconstrained optimum, if it is feasible it is the answer.
  Vertex low = oracle(m, 0.0, nullptr, options, out.oracle_calls);
  Vertex high;
  double lambda = 0.0;
  if (low.J_C <= d + cost_tol) {
    high = low;
  } else {
    // Find a feasible supporting policy by doubling lambda.
    double lambda_high = reward_scale / cost_scale;
    for (;;) {
      high = oracle(m, lambda_high, &low.actions, options, out.oracle_calls);
      if (high.J_C <= d + cost_tol) break;
      lambda_high *= 2.0;
      if (lambda_high > 1e15 * reward_scale)
        throw NumericalError("constrained optimum: no feasible supporting policy found");
    }

    // Intersect the two lines; the oracle at the crossing either confirms the
    // breakpoint or yields a new vertex that replaces one side.
    for (;;) {
      lambda = (low.J_R - high.J_R) / (low.J_C - high.J_C);
      Vertex mid = oracle(m, lambda, &high.actions, options, out.oracle_calls);
      const double support = low.lagrangian(lambda, d);
      if (mid.lagrangian(lambda, d) <= support + 1e-10 * std::max(1.0, std::abs(support))) break;
      if (mid.J_C > d + cost_tol) {
        low = std::move(mid);
      } else {
        high = std::move(mid);
      }
      if (out.oracle_calls > 100000)
        throw NumericalError("constrained optimum: dual search did not end");
    }
    lambda = std::max(0.0, lambda);
  }

  // Mix the occupancy measures so that J_C = d exactly (theta on the low policy).
  const double theta =
      (low.J_C - high.J_C) > cost_tol ? (d - high.J_C) / (low.J_C - high.J_C) : 0.0;
  out.weight_low = std::clamp(theta, 0.0, 1.0);
  out.lambda = lambda;
  out.policy_low = low.actions;
  out.policy_high = high.actions;

  // Stationary policy of the mixed occupancy: pi(a|s) = q(s,a) / sum_a q(s,a).
  const Index S = m.num_states;
  out.policy = Policy::Zero(S, m.num_actions);
  for (Index s = 0; s < S; ++s) {
    const double ql = out.weight_low * std::max(0.0, low.occupancy[s]);
    const double qh = (1.0 - out.weight_low) * std::max(0.0, high.occupancy[s]);
    if (ql + qh > 0.0) {
      out.policy(s, low.actions[s]) += ql / (ql + qh);
      out.policy(s, high.actions[s]) += qh / (ql + qh);
    } else {
      out.policy(s, high.actions[s]) = 1.0;
    }
  }
  const Evaluation e = evaluate(m, out.policy, options);
  out.J_R = e.J_R;
  out.J_C = e.J_C;
  out.report = e.report;
  return out;
}

}  // namespace mice::cmdp
