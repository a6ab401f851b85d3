// Certificates (proofs_check/certify.hpp, rational.hpp): exact slacks against closed
// forms, enclosures against known digits, the exact solve against the double one.
#include <catch2/catch.hpp>

#include <cmath>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "fixtures.hpp"
#include "lib/rng.hpp"
#include "proofs_check/certify.hpp"

using namespace mice;
using namespace mice::proofs;

namespace {

// The variant index of `name` in `check`.
std::size_t variant_of(const Check& check, const std::string& name) {
  for (std::size_t k = 0; k < check.variants.size(); ++k)
    if (check.variants[k].name == name) return k;
  FAIL("no variant " << name);
  return 0;
}

}  // namespace

TEST_CASE("certify: eq. 72 as printed fails by exactly h g^t / (2 (1-g)) when c^I = h/2") {
  // One state, c^I = h/2 everywhere: I = h / (2 (1-g)) and eq. 72's upper end is
  // h (1-g^t) / (2 (1-g)); with h = g = 1/2 and t = 5 the slack is -1/64, and the
  // t -> infinity and truncated forms hold with slack exactly 0.
  Instance x = testing::one_state(0.3, 0.7, 0.25, 0.25, /*h=*/0.5, /*gamma=*/0.5);
  const Check& c = find_check("ci_bounds");
  const Certificate printed = certify(x, c, variant_of(c, "printed"));
  CHECK(printed.verdict == Certified::kFails);
  CHECK(printed.slack.lo == Rational(-1) / 64);
  CHECK(printed.slack.hi == Rational(-1) / 64);
  for (const char* name : {"infinite_t", "truncated", "c_range"}) {
    INFO(name);
    const Certificate k = certify(x, c, variant_of(c, name));
    CHECK(k.verdict == Certified::kHolds);
    CHECK(k.slack.lo == 0);
    CHECK(k.slack.hi == 0);
  }
}

TEST_CASE("certify: eq. 66 read literally misses Q*_C by g / (2 (1-g)), enclosed") {
  for (const double g : {0.5, 0.75, 0.9}) {
    const Instance x = testing::coin_flip(g);
    const Check& c = find_check("theorem3");
    const Certificate k = certify(x, c, variant_of(c, "literal"));
    const Rational G(g), gap = G / (2 * (1 - G));
    INFO(g << ": [" << round_down(k.slack.lo) << ", " << round_up(k.slack.hi) << "]");
    CHECK(k.verdict == Certified::kFails);
    CHECK(k.slack.lo <= -gap);
    CHECK(k.slack.hi >= -gap);
    CHECK(k.slack.width() < Rational(1, 1000000000));
  }
}

TEST_CASE("certify: with one successor per pair eq. 66 read literally is Bellman's, gap 0") {
  // Deterministic moves: min_a' E[Q] = E[min_a' Q], so the fixed points coincide; the
  // residual enclosure contains 0 and cannot decide, the exact solve finds slack 0.
  Instance x = testing::coin_flip(0.7);
  std::vector<Triplet> t = {{0, 1, 1.0}, {1, 0, 1.0}, {2, 0, 1.0}, {3, 1, 1.0}};
  x.model.P.setFromTriplets(t.begin(), t.end());
  x.model.C << 0.1, 0.3, 0.3, 0.1;  // no double is exact here, so the residuals are not 0
  const Check& c = find_check("theorem3");
  const Certificate k = certify(x, c, variant_of(c, "literal"));
  CHECK(k.verdict == Certified::kHolds);
  CHECK(k.slack.lo == 0);
  CHECK(k.slack.hi == 0);
  CHECK(k.note.find("exactly") != std::string::npos);
}

TEST_CASE("certify: the identities hold exactly, with slack 0, on random instances") {
  for (std::uint64_t i = 0; i < 6; ++i) {
    const Instance x = random_instance(3, i);
    INFO(x.id);
    for (const char* name : {"pdl", "lemma1", "lemma4"}) {
      const Check& c = find_check(name);
      for (std::size_t v = 0; v < c.variants.size(); ++v) {
        const Certificate k = certify(x, c, v);
        CHECK(k.verdict == Certified::kHolds);
        CHECK(k.slack.lo == 0);
        CHECK(k.slack.hi == 0);
      }
    }
  }
}

TEST_CASE("certify: eq. 58's eps_C, with A_C of pi_{k+1} itself, is exactly 0") {
  // Then eq. 58 and eq. 70 with eps_next bound J_C(pi_{k+1}) by d - I and d: the exact
  // slack has width 0 (no sqrt enters).
  const Check& c = find_check("cpo_bound");
  for (std::uint64_t i = 0; i < 20; ++i) {
    const Instance x = random_instance(5, i);
    const Certificate k = certify(x, c, variant_of(c, "eps_next"));
    if (k.verdict == Certified::kNotApplicable) continue;
    INFO(x.id << " " << k.note);
    CHECK(k.slack.width() == 0);
  }
}

TEST_CASE("rational: enclosures contain the true value and are narrow") {
  const Enclosure r2 = sqrt_enclosure(Rational(2));
  CHECK(r2.lo * r2.lo <= 2);
  CHECK(r2.hi * r2.hi >= 2);
  CHECK(r2.width() > 0);
  CHECK(r2.width() <
        Rational(1) / Rational(std::uint64_t{1} << 62) / Rational(std::uint64_t{1} << 62));
  const Enclosure l3 = log_enclosure(Rational(3));
  // log 3 = 1.09861228866810969139524523692...
  CHECK(l3.lo <=
        Rational(1098612288668109691, 1000000000000000000) + Rational(1, 1000000000000000000));
  CHECK(l3.hi >= Rational(1098612288668109691, 1000000000000000000));
  CHECK(round_down(l3.lo) <= std::log(3.0));
  CHECK(round_up(l3.hi) >= std::log(3.0));
  const Enclosure l1 = log_enclosure(Rational(1));
  CHECK(l1.lo == 0);
  CHECK(l1.hi == 0);
  // Products of signed intervals take the extreme corners.
  const Enclosure p = Enclosure{-2, 3} * Enclosure{-5, 1};
  CHECK(p.lo == -15);
  CHECK(p.hi == 10);
}

TEST_CASE("rational: the exact values and occupancy agree with the double solve") {
  cmdp::GarnetParams gp;
  gp.states = 30;
  gp.actions = 3;
  gp.seed = 7;
  const cmdp::Cmdp m = cmdp::garnet(gp);
  Rng rng(11);
  cmdp::Policy pi(m.num_states, m.num_actions);
  for (Index s = 0; s < m.num_states; ++s) {
    for (Index a = 0; a < m.num_actions; ++a) pi(s, a) = uniform01(rng) + 0.1;
    pi.row(s) /= pi.row(s).sum();
  }
  double change = 0.0;
  const QCmdp q = to_rational(m, change);
  const QMat qpi = to_distribution_rows(pi, change);
  CHECK(change < 1e-15);
  for (Index s = 0; s < q.S; ++s) {
    Rational row = 0;
    for (Index a = 0; a < q.A; ++a) row += qpi(s, a);
    CHECK(row == 1);  // on the simplex exactly
  }
  const cmdp::Evaluation e = cmdp::evaluate(m, pi);
  const QVec V = values(q, qpi, q.C);
  const QVec d = occupancy(q, qpi);
  Rational total = 0;
  for (Index s = 0; s < q.S; ++s) {
    CHECK(std::abs(static_cast<double>(V[s]) - e.V_C[s]) <= 1e-12 * (1 + std::abs(e.V_C[s])));
    CHECK(std::abs(static_cast<double>(d[s]) - e.occupancy[s]) <= 1e-13);
    total += d[s];
  }
  CHECK(total == 1);  // (I - g P)^T d = (1-g) rho sums to exactly 1
}
