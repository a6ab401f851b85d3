#include "finite_cmdp/trust_region.hpp"

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

namespace mice::cmdp {

namespace {

// Smallest probability the solver may give an action pi_k supports (keeps log finite).
constexpr double kFloor = 1e-15;

// The data NLopt's callbacks see.
struct Callbacks {
  const TrustRegionProblem* p;
  Index S, A;
};

Policy as_policy(const double* x, Index S, Index A) { return Eigen::Map<const RowMat>(x, S, A); }

// Objective (to maximize) and its gradient d(s) objective(s, a).
double objective_fn(unsigned n, const double* x, double* grad, void* data) {
  const auto& c = *static_cast<Callbacks*>(data);
  double f = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    const double g = c.p->occupancy(i / c.A) * c.p->objective(i / c.A, i % c.A);
    f += g * x[i];
    if (grad) grad[i] = g;
  }
  return f;
}

// Cost constraint minus threshold (NLopt wants <= 0).
double cost_fn(unsigned n, const double* x, double* grad, void* data) {
  const auto& c = *static_cast<Callbacks*>(data);
  const double scale = 1.0 / (1.0 - c.p->gamma);
  double f = c.p->offset - c.p->threshold;
  for (unsigned i = 0; i < n; ++i) {
    const double g = scale * c.p->occupancy(i / c.A) * c.p->constraint(i / c.A, i % c.A);
    f += g * x[i];
    if (grad) grad[i] = g;
  }
  return f;
}

// Average KL minus delta, gradient d(s) (log(x / pi_k) + 1) on pi_k's support.
double kl_fn(unsigned n, const double* x, double* grad, void* data) {
  const auto& c = *static_cast<Callbacks*>(data);
  double f = -c.p->delta;
  for (unsigned i = 0; i < n; ++i) {
    const double q = c.p->pi_k(i / c.A, i % c.A), w = c.p->occupancy(i / c.A);
    const double xi = std::max(x[i], kFloor);
    if (q > 0) f += w * xi * std::log(xi / q);
    if (grad) grad[i] = q > 0 ? w * (std::log(xi / q) + 1.0) : 0.0;
  }
  return f;
}

// Sum of state s's row minus 1 (equality constraint).
struct RowData {
  Index s, A;
};
double row_fn(unsigned n, const double* x, double* grad, void* data) {
  const auto& r = *static_cast<RowData*>(data);
  double f = -1.0;
  for (unsigned i = 0; i < n; ++i) {
    const bool in_row = static_cast<Index>(i) / r.A == r.s;
    if (in_row) f += x[i];
    if (grad) grad[i] = in_row ? 1.0 : 0.0;
  }
  return f;
}

bool feasible(const TrustRegionProblem& p, const Policy& pi, double tol) {
  return trust_region_cost(p, pi) <= p.threshold + tol && trust_region_kl(p, pi) <= p.delta + tol;
}

}  // namespace

double trust_region_cost(const TrustRegionProblem& p, const Policy& pi) {
  return p.offset +
         p.occupancy.dot(pi.cwiseProduct(p.constraint).rowwise().sum()) / (1.0 - p.gamma);
}

double trust_region_kl(const TrustRegionProblem& p, const Policy& pi) {
  double kl = 0.0;
  for (Index s = 0; s < pi.rows(); ++s)
    for (Index a = 0; a < pi.cols(); ++a)
      if (pi(s, a) > 0)
        kl += p.occupancy(s) * pi(s, a) *
              (p.pi_k(s, a) > 0 ? std::log(pi(s, a) / p.pi_k(s, a)) : INFINITY);
  return kl;
}

TrustRegionResult solve_trust_region(const TrustRegionProblem& p, const TrustRegionParams& params) {
  const Index S = p.pi_k.rows(), A = p.pi_k.cols();
  const auto n = static_cast<unsigned>(S * A);
  Callbacks cb{&p, S, A};
  std::vector<RowData> rows(static_cast<std::size_t>(S));

  // SLSQP over pi(a|s) in [0, 1] (0 where pi_k is 0), rows summing to one.
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  std::vector<double> lower(n), upper(n), x(n);
  for (unsigned i = 0; i < n; ++i) {
    const double q = p.pi_k(i / A, i % A);
    lower[i] = q > 0 ? kFloor : 0.0;
    upper[i] = q > 0 ? 1.0 : 0.0;
    x[i] = q;
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_max_objective(objective_fn, &cb);
  opt.add_inequality_constraint(cost_fn, &cb, 1e-14);
  opt.add_inequality_constraint(kl_fn, &cb, 1e-14);
  for (Index s = 0; s < S; ++s) {
    rows[s] = {s, A};
    opt.add_equality_constraint(row_fn, &rows[s], 1e-14);
  }
  opt.set_xtol_rel(params.xtol);
  opt.set_maxeval(params.max_evaluations);
  TrustRegionResult r;
  double f = 0.0;
  try {
    r.status = "nlopt " + std::to_string(static_cast<int>(opt.optimize(x, f)));
  } catch (const std::exception& e) {
    r.status = std::string("nlopt failed: ") + e.what();
  }

  // Project rows onto the simplex (clip, renormalize) and re-check exactly.
  Policy pi = as_policy(x.data(), S, A).cwiseMax(0.0);
  for (Index s = 0; s < S; ++s) {
    const double sum = pi.row(s).sum();
    pi.row(s) = sum > 0 ? Policy(pi.row(s) / sum) : Policy(p.pi_k.row(s));
  }
  const double tol = params.feasibility_tolerance;
  if (!feasible(p, pi, tol) && feasible(p, p.pi_k, tol)) {
    // Pull back: the constraints are convex along the segment, pi_k is feasible.
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (feasible(p, (1 - mid) * p.pi_k + mid * pi, tol) ? lo : hi) = mid;
    }
    pi = (1 - lo) * p.pi_k + lo * pi;
    r.status += ", pulled back to weight " + std::to_string(lo);
  }
  r.pi = pi;
  r.objective = p.occupancy.dot(pi.cwiseProduct(p.objective).rowwise().sum());
  r.cost = trust_region_cost(p, pi);
  r.kl = trust_region_kl(p, pi);
  r.feasible = feasible(p, pi, tol);
  return r;
}

}  // namespace mice::cmdp
