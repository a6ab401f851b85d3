// The exact problem-9 solver against brute force on small problems.
#include <catch2/catch.hpp>
#include <cmath>

#include "finite_cmdp/trust_region.hpp"
#include "proofs_check/exact.hpp"
#include "tests/proofs/fixtures.hpp"

using namespace mice;
using namespace mice::cmdp;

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
    double best = -INFINITY;
    for (int k = 0; k <= 200000; ++k) {
      Policy pi(1, 2);
      pi << k / 200000.0, 1 - k / 200000.0;
      if (trust_region_cost(p, pi) <= d && trust_region_kl(p, pi) <= p.delta)
        best = std::max(best, e.pi.occupancy.dot(pi.cwiseProduct(p.objective).rowwise().sum()));
    }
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
