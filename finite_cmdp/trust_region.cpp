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

// Fills the result's values for the policy `pi` and its exact re-check.
void finish(const TrustRegionProblem& p, const Policy& pi, double tol, TrustRegionResult& r) {
  r.pi = pi;
  r.objective = trust_region_objective(p, pi);
  r.cost = trust_region_cost(p, pi);
  r.kl = trust_region_kl(p, pi);
  r.feasible = feasible(p, pi, tol);
}

// Bisection steps of the dual solver (they halve an 80-wide log interval to below 1e-28).
constexpr int kBisections = 100;

// pi(a|s) ~ pi_k(a|s) exp(direction(s, a) / beta) in the states with d(s) > 0, on pi_k's
// support; beta = 0 gives pi_k restricted to the best actions of the direction.
void tilt(const TrustRegionProblem& p, const RowMat& direction, double beta, Policy& out) {
  for (Index s = 0; s < out.rows(); ++s) {
    out.row(s) = p.pi_k.row(s);
    if (!(p.occupancy(s) > 0)) continue;
    double top = -INFINITY;
    for (Index a = 0; a < out.cols(); ++a)
      if (p.pi_k(s, a) > 0) top = std::max(top, direction(s, a));
    double sum = 0.0;
    for (Index a = 0; a < out.cols(); ++a) {
      const double q = p.pi_k(s, a);
      const double w = q <= 0                   ? 0.0
                       : beta > 0               ? q * std::exp((direction(s, a) - top) / beta)
                       : direction(s, a) == top ? q
                                                : 0.0;
      sum += out(s, a) = w;
    }
    out.row(s) /= sum;
  }
}

// The policy of tilt(direction, beta) with the smallest beta whose average KL is <= delta
// (beta = 0 when the greedy policy is inside the region): bisection on log beta. Returns
// that beta.
double kl_boundary(const TrustRegionProblem& p, const RowMat& direction, Policy& pi) {
  tilt(p, direction, 0.0, pi);
  if (trust_region_kl(p, pi) <= p.delta) return 0.0;
  const double scale = std::max(direction.cwiseAbs().maxCoeff(), 1e-300);
  double lo = std::log(scale) - 40.0, hi = std::log(scale) + 40.0;
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    tilt(p, direction, std::exp(mid), pi);
    (trust_region_kl(p, pi) <= p.delta ? hi : lo) = mid;
  }
  tilt(p, direction, std::exp(hi), pi);
  return std::exp(hi);
}

// Golden-section search for the minimum of a unimodal f on [lo, hi]; returns the best x
// seen (its value in `best`).
template <typename F>
double golden_minimum(F f, double lo, double hi, int iterations, double& best) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi, c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(c), fd = f(d);
  for (int k = 0; k < iterations; ++k) {
    if (fc <= fd) {
      b = d, d = c, fd = fc;
      c = b - r * (b - a);
      fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + r * (b - a);
      fd = f(d);
    }
  }
  best = std::min(fc, fd);
  return fc <= fd ? c : d;
}

// sum_s d(s) beta log sum_a pi_k exp(direction / beta) (beta = 0: the max over pi_k's
// support), the per-state log-sum-exp shifted by its maximum.
double soft_max_value(const TrustRegionProblem& p, const RowMat& direction, double beta) {
  double total = 0.0;
  for (Index s = 0; s < direction.rows(); ++s) {
    if (!(p.occupancy(s) > 0)) continue;
    double top = -INFINITY;
    for (Index a = 0; a < direction.cols(); ++a)
      if (p.pi_k(s, a) > 0) top = std::max(top, direction(s, a));
    double v = top;
    if (beta > 0) {
      double sum = 0.0;
      for (Index a = 0; a < direction.cols(); ++a)
        if (p.pi_k(s, a) > 0) sum += p.pi_k(s, a) * std::exp((direction(s, a) - top) / beta);
      v += beta * std::log(sum);
    }
    total += p.occupancy(s) * v;
  }
  return total;
}

// min over beta >= 0 of soft_max_value(direction, beta) + beta delta: golden section on
// log beta over 80 e-folds around the direction's scale, and beta = 0. Returns beta.
double best_beta(const TrustRegionProblem& p, const RowMat& direction, double& value) {
  const double scale = std::max(direction.cwiseAbs().maxCoeff(), 1e-300);
  const auto f = [&](double t) {
    const double beta = std::exp(t);
    return soft_max_value(p, direction, beta) + beta * p.delta;
  };
  double inner = 0.0;
  const double t = golden_minimum(f, std::log(scale) - 40.0, std::log(scale) + 40.0, 120, inner);
  const double at_zero = soft_max_value(p, direction, 0.0);
  value = std::min(inner, at_zero);
  return inner < at_zero ? std::exp(t) : 0.0;
}

}  // namespace

TrustRegionCertificate certify_trust_region(const TrustRegionProblem& p, const Policy& pi) {
  const RowMat h = p.constraint / (1.0 - p.gamma);
  const double budget = p.threshold - p.offset;
  RowMat direction(h.rows(), h.cols());
  // phi(nu) = min_beta D(nu, beta), convex in nu: bracket its minimum by doubling, then
  // golden section on [0, hi].
  const auto phi = [&](double nu) {
    direction = p.objective - nu * h;
    double v = 0.0;
    best_beta(p, direction, v);
    return v + nu * budget;
  };
  const double scale = std::max(p.objective.cwiseAbs().maxCoeff(), 1e-300) /
                       std::max(h.cwiseAbs().maxCoeff(), 1e-300);
  double hi = scale;
  for (int k = 0; k < 200 && phi(2 * hi) < phi(hi); ++k) hi *= 2;
  double best = 0.0;
  double nu = golden_minimum(phi, 0.0, 2 * hi, 120, best);
  const double at_zero = phi(0.0);
  if (at_zero <= best) best = at_zero, nu = 0.0;
  TrustRegionCertificate c;
  c.nu = nu;
  c.dual_bound = best;
  direction = p.objective - nu * h;
  double unused = 0.0;
  c.beta = best_beta(p, direction, unused);
  c.gap = best - trust_region_objective(p, pi);
  // The Lagrangian's maximizer at (nu, beta) against pi.
  Policy lagrangian(pi.rows(), pi.cols());
  tilt(p, direction, c.beta, lagrangian);
  c.kkt_residual = 0.0;
  for (Index s = 0; s < pi.rows(); ++s)
    if (p.occupancy(s) > 0)
      c.kkt_residual =
          std::max(c.kkt_residual, (pi.row(s) - lagrangian.row(s)).cwiseAbs().maxCoeff());
  return c;
}

double trust_region_dual_value(const TrustRegionProblem& p, double nu, double beta) {
  const RowMat direction = p.objective - nu * p.constraint / (1.0 - p.gamma);
  return soft_max_value(p, direction, beta) + beta * p.delta + nu * (p.threshold - p.offset);
}

double trust_region_cost_lower_bound(const TrustRegionProblem& p) {
  const RowMat minus_h = -p.constraint / (1.0 - p.gamma);
  double v = 0.0;
  best_beta(p, minus_h, v);  // v = min_beta [max-soft of -h + beta delta] = -(lower bound)
  return p.offset - v;
}

Policy trust_region_interior_point(const TrustRegionProblem& p, double fraction) {
  TrustRegionProblem shrunk = p;
  shrunk.delta = fraction * p.delta;
  Policy pi = p.pi_k;
  kl_boundary(shrunk, -p.constraint / (1.0 - p.gamma), pi);
  return pi;
}

double trust_region_cost(const TrustRegionProblem& p, const Policy& pi) {
  return p.offset +
         p.occupancy.dot(pi.cwiseProduct(p.constraint).rowwise().sum()) / (1.0 - p.gamma);
}

double trust_region_kl(const TrustRegionProblem& p, const Policy& pi) {
  // Sum over visited states of d(s) KL_s: an unvisited state adds 0 even where its KL is
  // infinite, and a state's KL is >= 0 (Gibbs) however its rounded terms sum.
  double kl = 0.0;
  for (Index s = 0; s < pi.rows(); ++s) {
    if (!(p.occupancy(s) > 0)) continue;
    double row = 0.0;
    for (Index a = 0; a < pi.cols(); ++a)
      if (pi(s, a) > 0)
        row += pi(s, a) * (p.pi_k(s, a) > 0 ? std::log(pi(s, a) / p.pi_k(s, a)) : INFINITY);
    kl += p.occupancy(s) * std::max(row, 0.0);
  }
  return kl;
}

double trust_region_objective(const TrustRegionProblem& p, const Policy& pi) {
  return p.occupancy.dot(pi.cwiseProduct(p.objective).rowwise().sum());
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
    x[i] = params.start.size() == p.pi_k.size()
               ? std::clamp(params.start(i / A, i % A), lower[i], upper[i])
               : q;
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
  finish(p, pi, tol, r);
  return r;
}

TrustRegionResult solve_trust_region_dual(const TrustRegionProblem& p,
                                          const TrustRegionParams& params) {
  const Index S = p.pi_k.rows(), A = p.pi_k.cols();
  const RowMat h = p.constraint / (1.0 - p.gamma);
  const double budget = p.threshold - p.offset;
  Policy pi(S, A);
  RowMat direction(S, A);

  // For a given nu: the KL-boundary policy of the direction objective - nu h.
  double beta = 0.0;
  auto boundary = [&](double nu) {
    direction = p.objective - nu * h;
    beta = kl_boundary(p, direction, pi);
  };
  auto cost_of = [&] { return p.occupancy.dot(pi.cwiseProduct(h).rowwise().sum()); };

  // nu = 0 when the cost constraint already holds there; else grow nu until it holds
  // (or give up: infeasible, least cost), then bisect keeping the feasible side.
  TrustRegionResult r;
  boundary(0.0);
  r.status = "dual, nu = 0";
  r.nu = 0.0;
  if (cost_of() > budget) {
    const double scale = std::max(p.objective.cwiseAbs().maxCoeff(), 1e-300) /
                         std::max(h.cwiseAbs().maxCoeff(), 1e-300);
    double lo = 0.0, hi = scale;
    bool reached = false;
    for (int k = 0; k < 60 && !reached; ++k) {
      boundary(hi);
      reached = cost_of() <= budget;
      if (!reached) lo = hi, hi *= 4.0;
    }
    if (reached) {
      for (int k = 0; k < kBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        boundary(mid);
        (cost_of() <= budget ? hi : lo) = mid;
      }
      boundary(hi);
      r.status = "dual, nu = " + std::to_string(hi);
      r.nu = hi;
    } else {
      // Least linearized cost in the region: the boundary policy of -h alone.
      kl_boundary(p, -h, pi);
      r.status = "dual, infeasible: least cost in the trust region";
      r.nu = NAN;
    }
  }
  finish(p, pi, params.feasibility_tolerance, r);
  r.beta = std::isnan(r.nu) ? NAN : beta;
  return r;
}

}  // namespace mice::cmdp
