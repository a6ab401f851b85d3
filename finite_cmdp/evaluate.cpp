#include "finite_cmdp/evaluate.hpp"

namespace mice::cmdp {

RowMat q_from_v(const Cmdp& m, const RowMat& stage, const Vec& V) {
  const Vec PV = m.P * V;  // row sa(s, a) = E[V(s') | s, a]
  return stage + m.gamma * Eigen::Map<const RowMat>(PV.data(), m.num_states, m.num_actions);
}

Vec policy_average(const Policy& pi, const RowMat& stage) {
  return pi.cwiseProduct(stage).rowwise().sum();
}

Evaluation evaluate(const Cmdp& m, const Policy& pi, const SolveOptions& options) {
  Evaluation e;
  PolicySystem system(m, pi, options);

  // Values: one system, two right-hand sides solved together.
  Mat rhs(m.num_states, 2);
  rhs << policy_average(pi, m.R), policy_average(pi, m.C);
  const Mat V = system.solve(rhs);
  e.V_R = V.col(0);
  e.V_C = V.col(1);

  // Action values and advantages.
  e.Q_R = q_from_v(m, m.R, e.V_R);
  e.Q_C = q_from_v(m, m.C, e.V_C);
  e.A_R = e.Q_R.colwise() - e.V_R;
  e.A_C = e.Q_C.colwise() - e.V_C;
  e.J_R = m.rho.dot(e.V_R);
  e.J_C = m.rho.dot(e.V_C);

  // Occupancy: the transposed system with right-hand side (1 - gamma) rho.
  e.occupancy = system.solve_transposed((1.0 - m.gamma) * m.rho);
  e.report = system.report();
  return e;
}

}  // namespace mice::cmdp
