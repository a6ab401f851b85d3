// check_update (proofs_check/bound.hpp) on a hand-made 2-state model where every term has a
// closed form, and its refusals of bad input.
// Source: proofs_check/bound.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "lib/error.hpp"
#include "proofs_check/bound.hpp"

using namespace mice;
using namespace mice::proofs;

namespace {

// Two states, two actions; action a moves to state a whatever the state; the cost is 1
// for action 1, the reward 2 for action 1; rho = (0.3, 0.7), gamma = 0.9, d = 7.
cmdp::Cmdp two_state_model() {
  cmdp::Cmdp m;
  m.num_states = 2;
  m.num_actions = 2;
  std::vector<Eigen::Triplet<double>> t;
  for (Index s = 0; s < 2; ++s)
    for (Index a = 0; a < 2; ++a) t.emplace_back(m.sa(s, a), a, 1.0);
  m.P.resize(4, 2);
  m.P.setFromTriplets(t.begin(), t.end());
  m.R = RowMat{{0, 2}, {0, 2}};
  m.C = RowMat{{0, 1}, {0, 1}};
  m.rho = Vec{{0.3, 0.7}};
  m.gamma = 0.9;
  m.threshold = 7.0;
  return m;
}

// The state-independent policy taking action 1 with probability p.
cmdp::Policy coin(double p) { return RowMat{{1 - p, p}, {1 - p, p}}; }

const BoundForm& form(const UpdateBound& b, const std::string& name) {
  for (const BoundForm& f : b.forms)
    if (f.name == name) return f;
  FAIL("no form " << name);
  return b.forms.front();
}

}  // namespace

TEST_CASE("bound: every term of a 2-state update against its closed form") {
  // pi_k takes action 1 w.p. p = 0.5, pi_{k+1} w.p. q = 0.6; c^I = 0.05 (action 0), 0.1
  // (action 1). Every state has the same policy and next-state law, so:
  //   J_C(pi) = P(action 1) / (1 - g), A_C^{pi_k}(s, a) = c(a) - p,
  //   E_{a~pi_{k+1}} A_C^{pi_k} = q - p in every state, KL and TV the same in every state,
  //   I = E_{pi_{k+1}}[c^I] / (1 - g) over trajectories and under d^{pi_k} alike.
  const double g = 0.9, p = 0.5, q = 0.6, delta = 0.05, d = 7.0;
  const RowMat ci{{0.05, 0.1}, {0.05, 0.1}};
  const UpdateBound b = check_update(two_state_model(), coin(p), coin(q), ci, delta);
  const double kl = q * std::log(q / p) + (1 - q) * std::log((1 - q) / (1 - p));
  const double I = ((1 - q) * 0.05 + q * 0.1) / (1 - g);  // 0.8
  const double eps = q - p, sq = (1 - g) * (1 - g);
  const double e = 1e-12;
  CHECK(b.J_C_k == Approx(p / (1 - g)).epsilon(e));
  CHECK(b.J_C_next == Approx(q / (1 - g)).epsilon(e));
  CHECK(b.J_R_next == Approx(2 * q / (1 - g)).epsilon(e));
  CHECK(b.kl_mean == Approx(kl).epsilon(e));
  CHECK(b.kl_max == Approx(kl).epsilon(e));
  CHECK(b.tv_mean == Approx(q - p).epsilon(e));
  CHECK(b.tv_max == Approx(q - p).epsilon(e));
  CHECK(b.eps_C_k == Approx(eps).epsilon(e));
  CHECK(std::abs(b.eps_C_next) < 1e-13);  // a policy's own advantage averages to 0
  CHECK(b.eps_EI == Approx(eps + I * (1 - g)).epsilon(e));
  // The linearization is exact here: the advantage does not depend on the state.
  CHECK(b.linearized_cpo == Approx(q / (1 - g)).epsilon(e));
  CHECK(b.linearized_mice == Approx(q / (1 - g) + I).epsilon(e));
  CHECK(b.I_trajectory == Approx(I).epsilon(e));
  CHECK(b.I_proof == Approx(I).epsilon(e));
  CHECK(b.in_trust_region);
  CHECK(b.feasible_cpo);
  CHECK(b.feasible_mice);  // 6.8 <= 7
  // The forms.
  CHECK(form(b, "cpo_tv").value == Approx(q / (1 - g) + 2 * g * eps * (q - p) / sq).epsilon(e));
  CHECK(form(b, "cpo_tv").dominant == "TV term");
  CHECK(form(b, "cpo_kl").value ==
        Approx(q / (1 - g) + std::sqrt(2 * kl) * g * eps / sq).epsilon(e));
  CHECK(form(b, "cpo_bound").value == Approx(d + std::sqrt(2 * delta) * g * eps / sq).epsilon(e));
  CHECK(form(b, "eq15").value == Approx(d - I + std::sqrt(2 * delta * g) * eps / sq).epsilon(e));
  CHECK(form(b, "eq58").value == Approx(d - I).epsilon(e));
  CHECK(form(b, "eq58").dominant == "-I");
  CHECK(form(b, "proof_supported").value ==
        Approx(d - I + std::sqrt(2 * delta) * g * eps / sq).epsilon(e));
  for (const BoundForm& f : b.forms) {
    CHECK(f.applies);
    CHECK(f.slack == Approx(f.value - b.J_C_next).epsilon(1e-15));
    CHECK(f.holds);
  }
  CHECK(b.holds());

  // A threshold under the linearized cost: the d-forms lose their premise, the a-priori
  // ones still apply (and hold).
  cmdp::Cmdp tight = two_state_model();
  tight.threshold = 6.5;  // CPO-feasible (6 <= 6.5), not problem-9 feasible (6.8 > 6.5)
  const UpdateBound t = check_update(tight, coin(p), coin(q), ci, delta);
  CHECK(t.feasible_cpo);
  CHECK_FALSE(t.feasible_mice);
  CHECK(form(t, "cpo_bound").applies);
  CHECK_FALSE(form(t, "proof_supported").applies);
  CHECK_FALSE(form(t, "eq15").applies);
  CHECK(form(t, "cpo_tv").applies);
  // A step outside the trust region: only the a-priori forms apply.
  const UpdateBound far = check_update(two_state_model(), coin(p), coin(0.95), ci, delta);
  CHECK_FALSE(far.in_trust_region);
  CHECK_FALSE(form(far, "cpo_bound").applies);
  CHECK(form(far, "cpo_kl").holds);
}

TEST_CASE("bound: failures are the applicable forms expected to hold that are exceeded") {
  UpdateBound b;
  b.forms.resize(3);
  b.forms[0].expected_to_hold = true;
  b.forms[0].holds = false;
  b.forms[1].expected_to_hold = false;  // a printed form that may fail
  b.forms[1].holds = false;
  b.forms[2].expected_to_hold = true;
  b.forms[2].holds = false;
  b.forms[2].applies = false;  // its premise does not hold
  REQUIRE(b.failures().size() == 1);
  CHECK(b.failures()[0] == &b.forms[0]);
  CHECK_FALSE(b.holds());
}

TEST_CASE("bound: bad input is refused naming the argument") {
  const cmdp::Cmdp m = two_state_model();
  const RowMat ci = RowMat::Zero(2, 2);
  CHECK_THROWS_WITH(check_update(m, coin(0.5), coin(0.6), ci, 0.0), Catch::Contains("--delta"));
  CHECK_THROWS_WITH(check_update(m, coin(0.5), coin(0.6), ci, NAN), Catch::Contains("--delta"));
  CHECK_THROWS_WITH(check_update(m, RowMat::Constant(3, 2, 0.5), coin(0.6), ci, 0.01),
                    Catch::Contains("--from"));
  CHECK_THROWS_WITH(check_update(m, coin(0.5), RowMat{{0.5, 0.6}, {0.5, 0.5}}, ci, 0.01),
                    Catch::Contains("--to"));
  CHECK_THROWS_WITH(check_update(m, coin(0.5), coin(0.6), RowMat{{0, -1}, {0, 0}}, 0.01),
                    Catch::Contains("--intrinsic[0][1]"));
  CHECK_THROWS_AS(check_update(m, coin(0.5), coin(0.6), RowMat::Zero(2, 3), 0.01), InputError);
}
