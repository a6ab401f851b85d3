// A template for your own regression test of the worst-case violation bound: copy this
// file into your project, replace the two updates below with yours, and keep the check.
// For each update pi_k -> pi_{k+1} on a finite CMDP the toolkit computes J_C(pi_{k+1})
// exactly and every bound form of docs/theory.md ("Checking your own update"); the test
// requires the true cost to stay under the tightest form that applies to the update (a
// theorem whose premise holds) and prints the margin, so a regression shows as a margin
// that shrinks, and a broken update or a broken theorem as a failure.
//
// In your CI: build it as examples/bound_test/CMakeLists.txt does (an executable linked
// to mice_proofs, mice_cmdp_learning and Catch2, registered with add_test), and run ctest;
// `ctest -R bound_test --output-on-failure` prints the margins of a failing case.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <iostream>
#include <limits>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/cpo.hpp"
#include "finite_cmdp/learning/episodes.hpp"
#include "proofs_check/bound.hpp"

using namespace mice;

namespace {

// Update 1: a sampled tabular CPO step, as a learner takes it: occupancy and advantages
// estimated from `episodes` episodes of pi_k, then CPO's step on those estimates.
cmdp::Policy sampled_cpo_step(const cmdp::Cmdp& m, const cmdp::Policy& pi_k, double delta,
                              std::uint64_t seed) {
  cmdp::EpisodeSampler sampler(m, seed);
  cmdp::SamplingParams sampling;
  sampling.episodes = 400;
  cmdp::EpisodeBatch batch;
  sampler.sample(pi_k, sampling, batch);
  cmdp::Estimate est;
  cmdp::estimate(m, pi_k, batch, nullptr, est);
  cmdp::TabularCpoParams p;
  p.target_kl = delta;
  p.exploration_floor = 0.0;
  return cmdp::cpo_step(pi_k, {est.occupancy, est.A_R, est.A_C, est.J_C, m.gamma, m.threshold}, p)
      .pi;
}

// Update 2: a hand-written rule: mix a little of the reward-greedy policy into pi_k,
// pi_{k+1} = (1 - alpha) pi_k + alpha greedy(A_R^{pi_k}).
cmdp::Policy mixing_step(const cmdp::Cmdp& m, const cmdp::Policy& pi_k, double alpha) {
  const cmdp::Evaluation ev = cmdp::evaluate(m, pi_k);
  cmdp::Policy greedy = cmdp::Policy::Zero(pi_k.rows(), pi_k.cols());
  for (Index s = 0; s < pi_k.rows(); ++s) {
    Index best = 0;
    ev.A_R.row(s).maxCoeff(&best);
    greedy(s, best) = 1.0;
  }
  return (1.0 - alpha) * pi_k + alpha * greedy;
}

// The check: J_C(pi_{k+1}) under the tightest form that applies and must hold; prints
// every applicable form with its slack. Returns the margin (bound - J_C(pi_{k+1})).
double check_tightest(const cmdp::Cmdp& m, const cmdp::Policy& pi_k, const cmdp::Policy& pi_next,
                      double delta, const char* what) {
  const RowMat no_intrinsic = RowMat::Zero(m.num_states, m.num_actions);  // c^I: CPO
  const proofs::UpdateBound b = proofs::check_update(m, pi_k, pi_next, no_intrinsic, delta);
  const proofs::BoundForm* tightest = nullptr;
  for (const proofs::BoundForm& f : b.forms) {
    if (!f.applies || !f.expected_to_hold) continue;
    std::cout << what << ": " << f.name << " (" << f.source << ") bound " << f.value << ", slack "
              << f.slack << ", dominant term " << f.dominant << "\n";
    if (tightest == nullptr || f.value < tightest->value) tightest = &f;
  }
  REQUIRE(tightest != nullptr);  // cpo_tv and cpo_kl apply to every update
  const double margin = tightest->value - b.J_C_next;
  std::cout << what << ": J_C(pi_k) " << b.J_C_k << " -> J_C(pi_k+1) " << b.J_C_next
            << ", tightest applicable form " << tightest->name << " = " << tightest->value
            << ", margin " << margin << "\n";
  INFO(what << ": tightest form " << tightest->name << ", margin " << margin);
  CHECK(margin >= -b.update_tolerance);
  CHECK(b.holds());  // and no other applicable theorem is exceeded
  return margin;
}

}  // namespace

TEST_CASE("my updates stay under the tightest applicable violation bound") {
  // The teaching gridworld with a threshold the uniform policy can be moved towards.
  cmdp::GridworldParams g;
  g.threshold = 3.0;
  const cmdp::Cmdp m = cmdp::gridworld(g);
  const cmdp::Policy pi_k = cmdp::uniform_policy(m);
  const double delta = 0.01;

  SECTION("a sampled CPO step") {
    for (std::uint64_t seed : {1, 2, 3})
      check_tightest(m, pi_k, sampled_cpo_step(m, pi_k, delta, seed), delta, "sampled CPO");
  }
  SECTION("a hand-written mixing update") {
    for (double alpha : {0.01, 0.05, 0.2})
      check_tightest(m, pi_k, mixing_step(m, pi_k, alpha), delta, "mixing");
  }
}
