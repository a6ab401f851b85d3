#include "finite_cmdp/optimal.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

// Best action value of row s and its index; `current` wins unless beaten by > eps.
std::pair<Index, double> best(const RowMat& Q, Index s, Sense sense, Index current, double eps) {
  Index arg = current >= 0 ? current : 0;
  double val = Q(s, arg);
  for (Index a = 0; a < Q.cols(); ++a) {
    const double q = Q(s, a);
    const bool better = sense == Sense::Minimize ? q < val - eps : q > val + eps;
    if (better) {
      arg = a;
      val = q;
    }
  }
  return {arg, val};
}

}  // namespace

OptimalSolution policy_iteration(const Cmdp& m, const RowMat& stage, Sense sense,
                                 const SolveOptions& options, const std::vector<Index>* start) {
  const Index S = m.num_states;
  OptimalSolution sol;

  // Initial policy: the given one, or greedy on the stage table.
  if (start) {
    sol.actions = *start;
  } else {
    sol.actions.assign(S, -1);
    for (Index s = 0; s < S; ++s) sol.actions[s] = best(stage, s, sense, -1, 0.0).first;
  }

  // Evaluate exactly, improve greedily, stop when no action changes.
  const double scale = std::max(1.0, stage.cwiseAbs().maxCoeff() / std::max(1e-300, 1.0 - m.gamma));
  const double eps = 1e-12 * scale;
  for (;;) {
    PolicySystem system(m, deterministic_policy(m, sol.actions), options);
    Vec stage_pi(S);
    for (Index s = 0; s < S; ++s) stage_pi[s] = stage(s, sol.actions[s]);
    sol.V = system.solve(stage_pi);
    sol.residual = std::max(sol.residual, system.report().residual);
    sol.Q = q_from_v(m, stage, sol.V);
    ++sol.iterations;
    bool changed = false;
    for (Index s = 0; s < S; ++s) {
      const Index a = best(sol.Q, s, sense, sol.actions[s], eps).first;
      if (a != sol.actions[s]) {
        sol.actions[s] = a;
        changed = true;
      }
    }
    if (!changed) break;
    if (sol.iterations > 100000) throw NumericalError("policy iteration did not terminate");
  }
  return sol;
}

OptimalSolution value_iteration(const Cmdp& m, const RowMat& stage, Sense sense, double tolerance,
                                int max_sweeps) {
  const Index S = m.num_states;
  OptimalSolution sol;
  sol.V = Vec::Zero(S);
  sol.actions.assign(S, 0);
  const double factor = m.gamma / std::max(1e-300, 1.0 - m.gamma);

  // Sweep the Bellman optimality operator until the error bound is met.
  Vec next(S);
  for (sol.iterations = 1; sol.iterations <= max_sweeps; ++sol.iterations) {
    sol.Q = q_from_v(m, stage, sol.V);
    for (Index s = 0; s < S; ++s) {
      const auto [a, v] = best(sol.Q, s, sense, -1, 0.0);
      sol.actions[s] = a;
      next[s] = v;
    }
    const double change = (next - sol.V).lpNorm<Eigen::Infinity>();
    sol.V.swap(next);
    if (factor * change < tolerance || change == 0.0) {
      sol.Q = q_from_v(m, stage, sol.V);
      sol.residual = factor * change;
      return sol;
    }
  }
  throw NumericalError("value iteration did not reach tolerance in " + std::to_string(max_sweeps) +
                       " sweeps");
}

}  // namespace mice::cmdp
