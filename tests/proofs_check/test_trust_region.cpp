// The exact problem-9 solver against brute force on small problems.
// Source: finite_cmdp/trust_region.cpp, proofs_check/exact.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "finite_cmdp/trust_region.hpp"
#include "proofs_check/exact.hpp"
#include "tests/proofs_check/fixtures.hpp"

using namespace mice;
using namespace mice::cmdp;

namespace {

// The best objective of a one-state, two-action problem over the feasible policies
// (q, 1 - q) on a grid of `steps` + 1 values of q.
double grid_best(const TrustRegionProblem& p, int steps) {
  double best = -INFINITY;
  for (int k = 0; k <= steps; ++k) {
    Policy pi(1, 2);
    pi << k / double(steps), 1 - k / double(steps);
    if (trust_region_cost(p, pi) <= p.threshold && trust_region_kl(p, pi) <= p.delta)
      best = std::max(best, p.occupancy.dot(pi.cwiseProduct(p.objective).rowwise().sum()));
  }
  return best;
}

}  // namespace

TEST_CASE("trust region: one state, two actions, matches a fine grid search") {
  // pi = (q, 1 - q): objective q*1 + (1-q)*0.25 (R), constraint (c_q + i_q)/(1-g) <= d,
  // KL((q,1-q) || (0.3,0.7)) <= delta.
  const proofs::Instance x = proofs::testing::one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  const proofs::Exact e = proofs::solve_exact(x);
  for (const double d : {9.0, 8.3, 7.6}) {
    TrustRegionProblem p{x.pi, e.pi.occupancy, e.pi.A_R, e.A_EI, e.pi.J_C, 0.8, d, 0.05};
    const TrustRegionResult r = solve_trust_region(p);
    INFO("d = " << d << " status " << r.status);
    REQUIRE(r.feasible);
    const double best = grid_best(p, 200000);
    CHECK(r.objective >= best - 1e-5);
    CHECK(r.objective <= best + 1e-5);
    CHECK(r.cost <= d + 1e-12);
    CHECK(r.kl <= p.delta + 1e-12);
  }
}

TEST_CASE("trust region: random instances, feasible answers no worse than feasible mixtures") {
  for (std::uint64_t i = 0; i < 20; ++i) {
    proofs::Instance x = proofs::random_instance(21, i);
    const proofs::Exact e = proofs::solve_exact(x);
    TrustRegionProblem p{x.pi,     e.pi.occupancy, e.pi.A_R,          e.A_EI,
                         e.pi.J_C, x.model.gamma,  x.model.threshold, x.delta};
    const TrustRegionResult r = solve_trust_region(p);
    if (!r.feasible) continue;
    CHECK(r.cost <= p.threshold + 1e-12);
    CHECK(r.kl <= p.delta + 1e-12);
    CHECK((r.pi.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
    // Any feasible mixture of pi_k and a random policy does not beat the optimum.
    for (double lambda : {0.01, 0.05, 0.2}) {
      const Policy q = (1 - lambda) * x.pi + lambda * x.pi_next;
      if (trust_region_cost(p, q) <= p.threshold && trust_region_kl(p, q) <= p.delta)
        CHECK(e.pi.occupancy.dot(q.cwiseProduct(p.objective).rowwise().sum()) <=
              r.objective + 1e-7);
    }
  }
}

TEST_CASE("trust region certificate: the grid optimum lies under the dual bound, the gap closes") {
  // The one-state problem of the grid search above: the dual bound is an upper bound on
  // the grid's best feasible objective (weak duality), and SLSQP's answer closes the gap.
  const proofs::Instance x = proofs::testing::one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  const proofs::Exact e = proofs::solve_exact(x);
  for (const double d : {9.0, 8.3, 7.6}) {
    TrustRegionProblem p{x.pi, e.pi.occupancy, e.pi.A_R, e.A_EI, e.pi.J_C, 0.8, d, 0.05};
    const TrustRegionResult r = solve_trust_region(p);
    REQUIRE(r.feasible);
    const TrustRegionCertificate c = certify_trust_region(p, r.pi);
    INFO("d = " << d << ", gap " << c.gap << ", nu " << c.nu << ", beta " << c.beta);
    const double best = grid_best(p, 20000);
    CHECK(c.dual_bound >= best - 1e-12);
    CHECK(c.gap >= -1e-10);
    CHECK(c.gap <= 1e-8);
    CHECK(c.kkt_residual <= 1e-5);
    // The cost constraint binds at d = 7.6 only: nu > 0 there (the cost term matters).
    if (d == 9.0) CHECK(c.nu == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("trust region certificate: random problems, gaps of both solvers, infeasibility") {
  int certified = 0, infeasible = 0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    proofs::Instance x = proofs::random_instance(21, i);
    const proofs::Exact e = proofs::solve_exact(x);
    TrustRegionProblem p{x.pi,     e.pi.occupancy, e.pi.A_R,          e.A_EI,
                         e.pi.J_C, x.model.gamma,  x.model.threshold, x.delta};
    const TrustRegionResult slsqp = solve_trust_region(p);
    const TrustRegionResult dual = solve_trust_region_dual(p);
    const double lower = trust_region_cost_lower_bound(p);
    // The lower bound is below the cost of every policy of the trust region.
    for (const TrustRegionResult* r : {&slsqp, &dual})
      if (r->kl <= p.delta + 1e-12) CHECK(lower <= r->cost + 1e-9);
    CHECK(lower <= trust_region_cost(p, x.pi) + 1e-12);  // pi_k is in the region (KL 0)
    if (!slsqp.feasible && !dual.feasible) {
      // Both solvers found nothing: the bound proves it when it exceeds d.
      if (lower > p.threshold) ++infeasible;
      continue;
    }
    const TrustRegionResult& best =
        !dual.feasible || (slsqp.feasible && slsqp.objective > dual.objective) ? slsqp : dual;
    const TrustRegionCertificate c = certify_trust_region(p, best.pi);
    INFO("instance " << i << ": gap " << c.gap);
    CHECK(c.gap >= -1e-9);
    // Any other feasible point lies under the bound too.
    for (const TrustRegionResult* r : {&slsqp, &dual})
      if (r->feasible) CHECK(r->objective <= c.dual_bound + 1e-10);
    if (c.gap <= 1e-8) ++certified;
    // A threshold below every policy of the region: the dual solver returns the least
    // cost in it, which the lower bound meets (the bound is tight), and it exceeds d.
    TrustRegionProblem q = p;
    q.threshold = lower - 1.0;
    const TrustRegionResult least = solve_trust_region_dual(q);
    CHECK_FALSE(least.feasible);
    CHECK(least.cost == Approx(lower).epsilon(1e-9).margin(1e-9));
    if (trust_region_cost_lower_bound(q) > q.threshold) ++infeasible;
  }
  CHECK(certified == 40);
  CHECK(infeasible == 40);
}

TEST_CASE("trust region: SLSQP starts from TrustRegionParams::start when given") {
  // One evaluation: from pi_k the answer stays near pi_k; from the optimum it is the
  // optimum (the fallback of theorem2's problem 9 restarts SLSQP this way).
  const proofs::Instance x = proofs::testing::one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  const proofs::Exact e = proofs::solve_exact(x);
  TrustRegionProblem p{x.pi, e.pi.occupancy, e.pi.A_R, e.A_EI, e.pi.J_C, 0.8, 9.0, 0.05};
  const TrustRegionResult best = solve_trust_region(p);
  REQUIRE(best.feasible);
  TrustRegionParams one;
  one.max_evaluations = 1;
  const TrustRegionResult from_k = solve_trust_region(p, one);
  one.start = best.pi;
  const TrustRegionResult from_best = solve_trust_region(p, one);
  CHECK(from_best.objective == Approx(best.objective).epsilon(1e-9));
  CHECK(from_k.objective < best.objective - 1e-6);
}
