#include "finite_cmdp/learning/pidlag.hpp"

#include <algorithm>
#include <cmath>

#include "finite_cmdp/trust_region.hpp"
#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

// pi'(a|s) ~ pi(a|s) exp(eta adv(s, a)), shifted by the row maximum against overflow.
void tilt(const Policy& pi, const RowMat& adv, double eta, Policy& out) {
  for (Index s = 0; s < pi.rows(); ++s) {
    const double top = adv.row(s).maxCoeff();
    double sum = 0.0;
    for (Index a = 0; a < pi.cols(); ++a)
      sum += out(s, a) = pi(s, a) * std::exp(eta * (adv(s, a) - top));
    out.row(s) /= sum;
  }
}

}  // namespace

const params::Table<TabularPidLagParams>& pidlag_table() {
  using P = TabularPidLagParams;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("target_kl", &P::target_kl, "KL target of the PIDLag policy step")
        .in(params::Range::above(0))
        .add("max_step", &P::max_step, "largest step size eta")
        .in(params::Range::above(0))
        .embed("", lagrange::param_table(),
               [](P& p) -> lagrange::PidLagrangeParams& { return p.pid; });
    return t;
  }();
  return table;
}

void validate(const TabularPidLagParams& p) {
  pidlag_table().check(p, [](const std::string& key) { return "pidlag." + key; });
}

Policy softmax_npg_step(const Policy& pi, const Vec& occupancy, const RowMat& adv,
                        const TabularPidLagParams& p, double* kl) {
  validate(p);
  TrustRegionProblem region;  // only pi_k and the occupancy: trust_region_kl's inputs
  region.pi_k = pi;
  region.occupancy = occupancy;
  Policy out(pi.rows(), pi.cols());

  // The largest eta in [0, max_step] within the KL target (the KL grows with eta).
  tilt(pi, adv, p.max_step, out);
  double eta = p.max_step;
  if (trust_region_kl(region, out) > p.target_kl) {
    double lo = 0.0, hi = p.max_step;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      tilt(pi, adv, mid, out);
      (trust_region_kl(region, out) <= p.target_kl ? lo : hi) = mid;
    }
    eta = lo;
    tilt(pi, adv, eta, out);
  }
  if (kl) *kl = trust_region_kl(region, out);
  return out;
}

}  // namespace mice::cmdp
