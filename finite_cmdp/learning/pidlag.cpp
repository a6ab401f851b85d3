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

void validate(const TabularPidLagParams& p) {
  lagrange::PidLagrange{p.pid};  // validates the controller's settings
  if (!(p.target_kl > 0.0) || !std::isfinite(p.target_kl))
    throw InputError("pidlag.target_kl", "must be finite and > 0");
  if (!(p.max_step > 0.0) || !std::isfinite(p.max_step))
    throw InputError("pidlag.max_step", "must be finite and > 0");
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
