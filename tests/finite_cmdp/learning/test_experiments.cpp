// Tests for the lemma-2, theorem-3 and section-4.1 experiments.
// Source: finite_cmdp/generators.cpp, finite_cmdp/learning/experiments.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/experiments.hpp"

using namespace mice;
using namespace mice::cmdp;

namespace {
Cmdp garnet_model(Index states, std::uint64_t seed) {
  GarnetParams g;
  g.states = states;
  g.actions = 3;
  g.branching = 3;
  g.seed = seed;
  g.threshold = 1.0;
  return garnet(g);
}
}  // namespace

TEST_CASE("lemma 2 holds as an identity for the targets actually used", "[experiments]") {
  const Cmdp m = garnet_model(15, 2);
  Lemma2Params p;
  p.updates = 40000;
  p.max_records = 100;
  const Lemma2Result r = check_lemma2(m, p);
  REQUIRE(r.pairs == 45);
  REQUIRE(r.rel_proof_form <= 1e-12);
  REQUIRE(r.rel_printed_expected <= 1e-12);
  // The printed t_n along sampled updates is not an identity (a finding, kept visible).
  REQUIRE(r.rel_printed_sampled > 1e-6);
}

TEST_CASE("the eq. 30 checker detects a wrong record", "[experiments]") {
  // A constant target difference: q_{n+1} = q_n + alpha (t + q* - q_n) by hand.
  const double alpha = 0.25, q_star = 2.0;
  std::vector<double> q = {0.0}, t(10, 0.5);
  for (int n = 0; n < 10; ++n) q.push_back((1 - alpha) * q.back() + alpha * (t[n] + q_star));
  REQUIRE(lemma2_max_error(q, t, q_star, alpha, {0, 3}) < 1e-15);
  t[4] += 1e-6;
  REQUIRE(lemma2_max_error(q, t, q_star, alpha, {0, 3}) > 1e-7);
}

TEST_CASE("log-log slope fit recovers a power law", "[experiments]") {
  std::vector<Index> x;
  std::vector<double> y;
  for (Index k = 1; k <= 20; ++k) {
    x.push_back(k * k * 10);
    y.push_back(3.0 * std::pow(double(x.back()), -0.6));
  }
  REQUIRE(fit_log_slope(x, y, 0.5) == Approx(-0.6).epsilon(1e-12));
}

TEST_CASE("Student-t interval matches the tabulated quantile", "[experiments]") {
  // n = 10, 95%: t_{0.975, 9} = 2.2621571627 (standard tables).
  std::vector<double> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const SeedStatistic s = seed_statistic(v, 0.95);
  const double half = 2.2621571627 * std::sqrt(55.0 / 6.0) / std::sqrt(10.0);
  REQUIRE(s.mean == 5.5);
  REQUIRE(s.high - s.mean == Approx(half).epsilon(1e-9));
  REQUIRE(s.mean - s.low == Approx(half).epsilon(1e-9));
}

TEST_CASE("theorem 3: decaying c^I converges to Q*_C, the gamma_I = 1 control to Q*_EI",
          "[experiments]") {
  const Cmdp m = garnet_model(10, 3);
  ConvergeParams p;
  p.updates = 3000000;
  p.samples = 20;
  const ConvergeResult r = run_converge(m, p);
  REQUIRE(r.drop >= 100.0);
  REQUIRE(r.decaying_converged);
  REQUIRE(r.control_converged_to_ei);
  REQUIRE(r.decaying.rate < 0.0);
  REQUIRE(r.decaying.t.front() == 0);
  REQUIRE(r.decaying.t.back() == p.updates);
}

TEST_CASE("section 4.1: min-based Q-learning with noisy targets underestimates", "[experiments]") {
  const Cmdp m = garnet_model(10, 4);
  UnderestimationParams p;
  p.seeds = 8;
  p.updates = 100000;
  p.noise_std = 0.3;
  const UnderestimationResult r = run_underestimation(m, p);
  REQUIRE(r.plain_final.high < 0.0);
  REQUIRE(r.plain_final.values.size() == 8);
}
