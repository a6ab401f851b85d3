// Optimal values of a finite MDP: policy iteration with exact evaluation, and
// value iteration as an independent cross-check.
#pragma once

#include <vector>

#include "finite_cmdp/evaluate.hpp"

namespace mice::cmdp {

/// Whether the stage value is a cost to minimize or a reward to maximize.
enum class Sense { Minimize, Maximize };

/// An optimal deterministic policy with its exact values.
struct OptimalSolution {
  Vec V;                       ///< V*(s)
  RowMat Q;                    ///< Q*(s, a)
  std::vector<Index> actions;  ///< an optimal action per state
  int iterations = 0;          ///< improvement steps (PI) or sweeps (VI)
  double residual = 0.0;       ///< worst linear-solve residual (PI) or Bellman residual (VI)
};

/// Policy iteration on the stage table (S x A): exact evaluation, greedy
/// improvement, switching an action only when it is better by more than a
/// relative 1e-12 (no cycling on ties). `start`, when given, is the initial policy.
OptimalSolution policy_iteration(const Cmdp& m, const RowMat& stage, Sense sense,
                                 const SolveOptions& options = {},
                                 const std::vector<Index>* start = nullptr);

/// Value iteration Q <- stage + gamma P opt_a' Q until the sup-norm error bound
/// gamma/(1-gamma) ||V_{k+1} - V_k|| is below `tolerance`.
OptimalSolution value_iteration(const Cmdp& m, const RowMat& stage, Sense sense,
                                double tolerance = 1e-11, int max_sweeps = 10000000);

/// The min-cost Q*_C (Sense::Minimize on C) of the extrinsic cost.
inline OptimalSolution min_cost(const Cmdp& m, const SolveOptions& o = {}) {
  return policy_iteration(m, m.C, Sense::Minimize, o);
}
/// The max-reward Q*_R.
inline OptimalSolution max_reward(const Cmdp& m, const SolveOptions& o = {}) {
  return policy_iteration(m, m.R, Sense::Maximize, o);
}

}  // namespace mice::cmdp
