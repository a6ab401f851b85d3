// Each check on hand-made instances with closed-form sides, and on random instances
// against independent dense solves.
// Source: proofs_check/checks.cpp, proofs_check/suite.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "lib/error.hpp"
#include "proofs_check/suite.hpp"
#include "tests/finite_cmdp/helpers.hpp"
#include "tests/proofs_check/fixtures.hpp"

using namespace mice;
using namespace mice::proofs;
using mice::proofs::testing::one_state;

namespace {

std::vector<Outcome> run(const std::string& name, const Instance& x) {
  return run_check(find_check(name), x);
}

// The one-state instance's closed forms: policy averages of R, C and c^I.
struct OneState {
  double p = 0.3, q = 0.9, i0 = 0.1, i1 = 0.25, g = 0.8;
  Instance x = one_state(p, q, i0, i1, 0.6, g);
  double avg(double u, double v, double w) const { return w * u + (1 - w) * v; }
  double r(double w) const { return avg(1.0, 0.25, w); }
  double c(double w) const { return avg(0.5, 2.0, w); }
  double i(double w) const { return avg(i0, i1, w); }
};

}  // namespace

TEST_CASE("pdl: both sides equal (r_pi' - r_pi)/(1-g) on one state") {
  const OneState k;
  const auto o = run("pdl", k.x);
  REQUIRE(o.size() == 2);
  CHECK(o[0].lhs == Approx((k.r(k.q) - k.r(k.p)) / (1 - k.g)).epsilon(1e-13));
  CHECK(o[0].rhs == Approx((k.r(k.q) - k.r(k.p)) / (1 - k.g)).epsilon(1e-13));
  CHECK(o[1].rhs == Approx((k.c(k.q) - k.c(k.p)) / (1 - k.g)).epsilon(1e-13));
  CHECK(o[0].holds);
  CHECK(o[1].holds);
  CHECK(o[0].tolerance > 0.0);
  CHECK(o[0].tolerance < 1e-10);
}

TEST_CASE("lemma1 and lemma4: closed-form sides on one state") {
  const OneState k;
  const double g = k.g;
  const auto l1 = run("lemma1", k.x)[0];
  CHECK(l1.lhs == Approx((k.c(k.q) + k.i(k.q) - k.c(k.p)) / (1 - g)).epsilon(1e-13));
  CHECK(l1.rhs == Approx((k.c(k.q) + k.i(k.q) - k.c(k.p)) / (1 - g)).epsilon(1e-13));
  CHECK(l1.holds);
  const auto l4 = run("lemma4", k.x)[0];
  CHECK(l4.lhs == Approx((k.c(k.q) - k.c(k.p)) / (1 - g)).epsilon(1e-13));
  CHECK(l4.rhs == Approx((k.c(k.q) - k.c(k.p)) / (1 - g)).epsilon(1e-13));
  CHECK(l4.holds);
}

TEST_CASE("ci_bounds: c^I = h/2 everywhere breaks the printed eq. 72 by h g^t / (2(1-g))") {
  const double h = 0.6, g = 0.8;
  const Instance x = one_state(0.3, 0.9, h / 2, h / 2, h, g);
  const auto o = run("ci_bounds", x);
  REQUIRE(o.size() == 4);
  CHECK(o[0].holds);  // c_range: c^I = h/2 is allowed
  CHECK(o[0].slack == 0.0);
  CHECK_FALSE(o[1].holds);  // printed: infinite-horizon I above h (1-g^t) / (2(1-g))
  CHECK(o[1].slack == Approx(-h * std::pow(g, 5) / (2 * (1 - g))).epsilon(1e-12));
  CHECK(o[2].holds);  // t -> infinity: I = h / (2(1-g)) exactly, slack 0 within tolerance
  CHECK(std::abs(o[2].slack) <= o[2].tolerance);
  CHECK(o[3].holds);  // truncated I_t meets the bound with equality
  CHECK(o[3].lhs == Approx(h * (1 - std::pow(g, 5)) / (2 * (1 - g))).epsilon(1e-13));
}

TEST_CASE("ci_bounds: a negative or too large c^I fails c_range") {
  CHECK_FALSE(run("ci_bounds", one_state(0.3, 0.9, -0.01, 0.1))[0].holds);
  const auto o = run("ci_bounds", one_state(0.3, 0.9, 0.1, 0.31, 0.6));
  CHECK_FALSE(o[0].holds);
  CHECK(o[0].slack == Approx(0.3 - 0.31));
}

TEST_CASE("theorem1: closed-form slack on one state") {
  const OneState k;
  const double g = k.g;
  const auto o = run("theorem1", k.x);
  REQUIRE(o.size() == 2);
  const double abar = k.c(k.q) + k.i(k.q) - k.c(k.p);  // E_{a~pi'}[A^EI(s, a | pi)]
  const double tv = std::abs(k.q - k.p);
  const double supported_slack = 2 * g * std::abs(abar) * tv / ((1 - g) * (1 - g));
  CHECK(o[0].lhs == Approx((k.c(k.q) + k.i(k.q) - k.c(k.p) - k.i(k.p)) / (1 - g)).epsilon(1e-13));
  CHECK(o[0].slack == Approx(supported_slack + k.i(k.p) / (1 - g)).epsilon(1e-12));
  CHECK(o[1].slack == Approx(supported_slack).epsilon(1e-12));
  CHECK(o[0].holds);
  CHECK(o[1].holds);
}

TEST_CASE("theorem1: with pi' = pi the supported bound is tight and the printed one is off by I") {
  Instance x = random_instance(5, 3);
  x.pi_next = x.pi;
  const auto o = run("theorem1", x);
  const Vec VI = cmdp::testing::dense_values(x.model, x.pi, x.intrinsic);
  CHECK(std::abs(o[1].slack) <= o[1].tolerance);
  CHECK(o[0].slack == Approx(x.model.rho.dot(VI)).epsilon(1e-9));
}

TEST_CASE("exact quantities agree with independent dense solves") {
  for (std::uint64_t i = 0; i < 20; ++i) {
    const Instance x = random_instance(7, i);
    const Exact e = solve_exact(x);
    const cmdp::Cmdp& m = x.model;
    const Vec VEI = cmdp::testing::dense_values(m, x.pi_next, m.C + x.intrinsic);
    const Vec VI = cmdp::testing::dense_values(m, x.pi_next, x.intrinsic);
    const double tol = 1e-9 * e.magnitude;
    CHECK((e.VEI_next - VEI).cwiseAbs().maxCoeff() <= tol);
    CHECK((e.VI_next - VI).cwiseAbs().maxCoeff() <= tol);
    CHECK(e.residual < 1e-10);
  }
}

TEST_CASE("every check expected to hold holds on 120 random and 4 built-in instances") {
  SuiteOptions o;
  o.instances = 120;
  o.builtin_instances = 4;
  o.seed = 11;
  const auto summaries = run_suite(o);
  for (const VariantSummary& s : summaries) {
    INFO(s.check->name << " " << s.info().name << " min slack " << s.min_slack << " at "
                       << s.min_id);
    if (!s.check->available) {
      CHECK(s.instances == 0);
      continue;
    }
    CHECK(s.instances + s.skipped == 124);
    if (s.info().expected_to_hold) CHECK(s.failures == 0);
  }
  CHECK_FALSE(expected_failure(summaries));
}

TEST_CASE("registry: the nine checks of docs/theory.md, unknown names rejected") {
  std::vector<std::string> names;
  for (const Check& c : registry()) names.push_back(c.name);
  CHECK(names == std::vector<std::string>{"pdl", "lemma1", "lemma4", "lemma2", "ci_bounds",
                                          "theorem1", "theorem2", "cpo_bound", "theorem3"});
  CHECK_THROWS_AS(find_check("lemma9"), InputError);
  CHECK_THROWS_AS(parse_check_list("pdl,nope"), InputError);
  CHECK(parse_check_list("pdl,lemma1,pdl").size() == 2);
  CHECK(parse_check_list("all").size() == 9);
  for (const Check& c : registry()) CHECK(c.available);
}

TEST_CASE(
    "theorem2 and cpo_bound on one state: J_C(pi_{k+1}) <= d - I exactly, eps_C^{pi_{k+1}} = 0") {
  // One state: d^{pi_k} = d^{pi_{k+1}} = 1, so the linearized constraint of problem 9 is
  // (c_{pi_{k+1}} + i_{pi_{k+1}})/(1-g) <= d, i.e. J_C(pi_{k+1}) <= d - I: every variant holds.
  Instance x = one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  x.delta = 0.05;
  // L(pi_k) = (1.55 + 0.205)/0.2 = 8.775 > d: pi_k is infeasible, the KL ball reaches q ~ 0.46.
  x.model.threshold = 7.7;
  const auto t2 = run("theorem2", x);
  REQUIRE(t2.size() == 8);
  for (const Outcome& o : t2) {
    CHECK(o.applicable);
    CHECK(o.holds);
  }
  // eps_C^{pi_{k+1}} = 0 makes the coefficient irrelevant: eq58 and eq58_coef64 agree.
  CHECK(std::abs(t2[0].slack - t2[1].slack) <= t2[0].tolerance);
  CHECK(t2[0].slack >= 0.0);
  const auto cpo = run("cpo_bound", x);
  CHECK(cpo[0].holds);
  CHECK(cpo[1].holds);
}

TEST_CASE("theorem2 is not applicable when problem 9 has no feasible point") {
  Instance x = one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  x.model.threshold = 0.0;  // J_C >= 0.5 / (1 - 0.8) for every policy
  for (const Outcome& o : run("theorem2", x)) CHECK_FALSE(o.applicable);
}

namespace {

// Two states, every action moving to either state with probability 1/2: min_a' E_s'[Q]
// and min_a' Q(s'_n, a') differ on most updates.
Instance two_state_uniform() {
  Instance x = one_state(0.3, 0.9, 0.1, 0.25, 0.6, 0.8);
  cmdp::Cmdp& m = x.model;
  m.num_states = 2;
  m.P.resize(4, 2);
  std::vector<Triplet> t;
  for (int sa = 0; sa < 4; ++sa)
    for (int s = 0; s < 2; ++s) t.push_back({sa, s, 0.5});
  m.P.setFromTriplets(t.begin(), t.end());
  m.R = RowMat::Constant(2, 2, 0.5);
  m.C = RowMat(2, 2);
  m.C << 0.5, 2.0, 1.0, 0.0;
  m.rho = Vec::Constant(2, 0.5);
  x.pi = cmdp::Policy::Constant(2, 2, 0.5);
  x.pi_next = x.pi;
  x.intrinsic = RowMat::Constant(2, 2, 0.1);
  x.id = "two_state_uniform";
  return x;
}

}  // namespace

TEST_CASE("lemma2: on one state (deterministic successor) all three forms of eq. 30 hold") {
  // With one successor, E_s'[Q_n(s', a')] = Q_n(s'_n, a'): the printed t_n is the target
  // the update used, so even the form expected to fail is an identity here.
  const auto o = run("lemma2", OneState{}.x);
  REQUIRE(o.size() == 3);
  for (const Outcome& v : o) {
    CHECK(v.applicable);
    CHECK(v.holds);
    CHECK(v.lhs <= 1e-13);
  }
}

TEST_CASE("lemma2: sampled successors break the printed t_n, not the proof form") {
  const auto o = run("lemma2", two_state_uniform());
  REQUIRE(o.size() == 3);
  CHECK_FALSE(o[0].holds);
  CHECK(o[0].lhs > 1e-3);
  CHECK(o[1].holds);
  CHECK(o[2].holds);
  CHECK_FALSE(find_check("lemma2").variants[0].expected_to_hold);
}

TEST_CASE("theorem3: one state converges to Q*_C, the control to Q*_EI, every tenth id runs") {
  const auto o = run("theorem3", OneState{}.x);
  REQUIRE(o.size() == 3);
  CHECK(o[2].holds);  // one successor: eq. 66 read literally is the Bellman operator
  CHECK(o[2].lhs <= o[2].tolerance);
  CHECK(o[0].applicable);
  CHECK(o[0].holds);
  CHECK(o[0].rhs >= 100.0);
  CHECK(o[1].holds);
  CHECK(o[1].lhs <= o[1].rhs);

  Instance x = OneState{}.x;
  x.id = "random:1:13";
  const auto skipped = run("theorem3", x);
  CHECK_FALSE(skipped[0].applicable);
  CHECK_FALSE(skipped[1].applicable);
  CHECK(skipped[2].applicable);  // the literal operator needs no learning run
  x.id = "random:1:20";
  for (const Outcome& v : run("theorem3", x)) CHECK(v.applicable);
}

TEST_CASE("theorem3 literal: min outside the expectation has a fixed point above Q*_C") {
  // s0 moves to s1 or s2 with probability 1/2 whatever the action; in s1 action 0 costs 1,
  // in s2 action 1 does; both then move to the absorbing, free s3. Q*_C(s0, .) = g E[min_a'
  // Q*_C(s', a')] = 0, but min_a' E_s'[Q(s', a')] = 1/2: the literal fixed point is g / 2 there.
  Instance x = OneState{}.x;
  cmdp::Cmdp& m = x.model;
  m.num_states = 4;
  m.num_actions = 2;
  std::vector<Triplet> t;
  for (Index a = 0; a < 2; ++a) {
    t.emplace_back(m.sa(0, a), 1, 0.5);
    t.emplace_back(m.sa(0, a), 2, 0.5);
    for (Index s = 1; s < 4; ++s) t.emplace_back(m.sa(s, a), 3, 1.0);
  }
  m.P.resize(8, 4);
  m.P.setFromTriplets(t.begin(), t.end());
  m.R = RowMat::Zero(4, 2);
  m.C = RowMat::Zero(4, 2);
  m.C(1, 0) = 1.0;
  m.C(2, 1) = 1.0;
  m.rho = Vec::Unit(4, 0);
  m.gamma = 0.8;
  x.id = "four_state";
  x.pi = x.pi_next = RowMat::Constant(4, 2, 0.5);
  x.intrinsic = RowMat::Zero(4, 2);
  const Outcome o = run("theorem3", x)[2];
  CHECK(o.lhs == Approx(0.8 / 2).epsilon(1e-10));
  CHECK_FALSE(o.holds);
  CHECK(o.slack == Approx(-0.4).epsilon(1e-10));
  CHECK_FALSE(find_check("theorem3").variants[2].expected_to_hold);
}

TEST_CASE("problem 9 in theorem2: every solve certified optimal or certified infeasible") {
  SuiteOptions o;
  o.checks = {&find_check("theorem2"), &find_check("cpo_bound")};
  o.instances = 60;
  o.builtin_instances = 4;
  o.threads = 1;
  for (const VariantSummary& s : run_suite(o)) {
    INFO(s.check->name << " " << s.info().name);
    CHECK(s.problem9_certified + s.problem9_uncertified + s.problem9_infeasible +
              s.problem9_solver_failed ==
          64);
    CHECK(s.problem9_uncertified == 0);
    CHECK(s.problem9_solver_failed == 0);
    CHECK(s.problem9_max_gap <= kCertifiedGap);
    CHECK(s.problem9_certified > 50);
  }
}
