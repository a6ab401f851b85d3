// Exact evaluation of a stochastic tabular policy (paper section 3).
#pragma once

#include "finite_cmdp/model.hpp"
#include "finite_cmdp/solver.hpp"

namespace mice::cmdp {

/// Everything exact about one policy: values, action values, advantages, returns
/// and the normalized discounted occupancy d^pi.
struct Evaluation {
  Vec V_R, V_C;        ///< V^pi for reward and extrinsic cost, length S
  RowMat Q_R, Q_C;     ///< Q^pi(s, a), S x A
  RowMat A_R, A_C;     ///< A^pi(s, a) = Q^pi(s, a) - V^pi(s)
  double J_R = 0.0;    ///< J_R(pi) = rho^T V_R
  double J_C = 0.0;    ///< J_C(pi) = rho^T V_C
  Vec occupancy;       ///< d^pi(s) = (1-gamma) sum_t gamma^t P(s_t = s | pi); sums to 1
  SolveReport report;  ///< solver used, worst residual, seconds
};

/// Solves (I - gamma P_pi) V = r_pi for reward and cost (one setup, two solves),
/// and (I - gamma P_pi)^T d = (1 - gamma) rho for the occupancy (eq. 45-46).
Evaluation evaluate(const Cmdp& m, const Policy& pi, const SolveOptions& options = {});

/// Q(s, a) = stage(s, a) + gamma sum_s' P(s'|s, a) V(s').
RowMat q_from_v(const Cmdp& m, const RowMat& stage, const Vec& V);

/// Policy-averaged stage value: out(s) = sum_a pi(a|s) stage(s, a).
Vec policy_average(const Policy& pi, const RowMat& stage);

}  // namespace mice::cmdp
