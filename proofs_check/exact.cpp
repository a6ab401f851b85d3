#include "proofs_check/exact.hpp"

#include "finite_cmdp/trust_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mice::proofs {

Exact solve_exact(const Instance& x) {
  const cmdp::Cmdp& m = x.model;
  Exact e;
  e.pi = cmdp::evaluate(m, x.pi);
  e.next = cmdp::evaluate(m, x.pi_next);
  e.A_EI = e.pi.A_C + x.intrinsic;

  // Values of c^I and c^E + c^I under pi.
  cmdp::PolicySystem sys_pi(m, x.pi);
  Mat b_pi(m.num_states, 2);
  b_pi << cmdp::policy_average(x.pi, x.intrinsic), cmdp::policy_average(x.pi, m.C + x.intrinsic);
  const Mat v_pi = sys_pi.solve(b_pi);
  e.VI_pi = v_pi.col(0);
  e.VEI_pi = v_pi.col(1);

  // Under pi': c^I, c^E + c^I and the stage pi' . A^EI(. | pi) (the trajectory sum of eq. 7).
  cmdp::PolicySystem sys_next(m, x.pi_next);
  Mat b_next(m.num_states, 3);
  b_next << cmdp::policy_average(x.pi_next, x.intrinsic),
      cmdp::policy_average(x.pi_next, m.C + x.intrinsic), cmdp::policy_average(x.pi_next, e.A_EI);
  const Mat v_next = sys_next.solve(b_next);
  e.VI_next = v_next.col(0);
  e.VEI_next = v_next.col(1);
  e.ei_trajectory = m.rho.dot(v_next.col(2));

  e.residual = std::max({e.pi.report.residual, e.next.report.residual, sys_pi.report().residual,
                         sys_next.report().residual});
  const double stage = std::max({1.0, m.R.cwiseAbs().maxCoeff(), m.C.cwiseAbs().maxCoeff(),
                                 x.intrinsic.cwiseAbs().maxCoeff()});
  e.magnitude = stage / (1.0 - m.gamma);
  return e;
}

double tolerance(const Exact& e, double gamma, Index states) {
  const double eps = std::numeric_limits<double>::epsilon();
  return 16.0 * (e.residual + static_cast<double>(states) * eps) * e.magnitude / (1.0 - gamma);
}

double occupancy_tolerance(const Instance& x, const Exact& e) {
  const double g = x.model.gamma;
  const auto S = static_cast<double>(x.model.num_states);
  return tolerance(e, g, x.model.num_states) * 2.0 * S / (1.0 - g);
}

double update_tolerance(const Instance& x, const Exact& e) {
  return occupancy_tolerance(x, e) + cmdp::TrustRegionParams{}.feasibility_tolerance;
}

Vec total_variation(const cmdp::Policy& p, const cmdp::Policy& q) {
  return 0.5 * (p - q).cwiseAbs().rowwise().sum();
}

Vec kl_divergence(const cmdp::Policy& p, const cmdp::Policy& q) {
  Vec kl = Vec::Zero(p.rows());
  for (Index s = 0; s < p.rows(); ++s)
    for (Index a = 0; a < p.cols(); ++a) {
      if (p(s, a) <= 0.0) continue;
      kl(s) += q(s, a) > 0.0 ? p(s, a) * std::log(p(s, a) / q(s, a))
                             : std::numeric_limits<double>::infinity();
    }
  return kl.cwiseMax(0.0);
}

double mean_over_occupancy(const Vec& d, const Vec& kl) {
  double mean = 0.0;
  for (Index s = 0; s < d.size(); ++s)
    if (d[s] > 0.0) mean += d[s] * kl[s];
  return mean;
}

}  // namespace mice::proofs
