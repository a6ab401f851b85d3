// The adversarial search and the parallel suite: decoded instances are valid, the
// search finds the known counterexamples within a small evaluation budget, and results
// do not depend on the number of threads.
// Source: proofs_check/search.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "lib/error.hpp"
#include "lib/rng.hpp"
#include "proofs_check/search.hpp"

using namespace mice;
using namespace mice::proofs;

namespace {

// Summaries compared field by field (the instances by id and slack).
void require_same(const std::vector<VariantSummary>& a, const std::vector<VariantSummary>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO(a[k].check->name << " " << a[k].info().name);
    CHECK(a[k].instances == b[k].instances);
    CHECK(a[k].failures == b[k].failures);
    CHECK(a[k].skipped == b[k].skipped);
    CHECK(a[k].min_slack == b[k].min_slack);
    CHECK(a[k].min_id == b[k].min_id);
    CHECK(a[k].slacks == b[k].slacks);
    CHECK(a[k].first_failure.has_value() == b[k].first_failure.has_value());
  }
}

}  // namespace

TEST_CASE("search: decoded instances are valid and follow their parameters") {
  Rng rng(3);
  for (const SearchShape shape : {SearchShape{2, 2, 1}, SearchShape{4, 3, 50}}) {
    std::vector<double> lower, upper;
    search_bounds(shape, SearchBox{}, lower, upper);
    const Index S = shape.states, A = shape.actions;
    REQUIRE(static_cast<Index>(lower.size()) == search_dimension(shape));
    REQUIRE(search_dimension(shape) == S * A * S + S + 5 * S * A + 4);
    for (int k = 0; k < 20; ++k) {
      std::vector<double> theta(lower.size());
      for (std::size_t i = 0; i < theta.size(); ++i) theta[i] = uniform(rng, lower[i], upper[i]);
      const Instance x = decode_instance(shape, theta, "t");
      CHECK_NOTHROW(validate(x, "decoded"));
      CHECK(x.intrinsic.minCoeff() >= 0.0);
      CHECK(x.intrinsic.maxCoeff() <= x.h / 2);
      CHECK(x.horizon == shape.horizon);
      // The scalars sit at the end of theta: gamma, h, delta, xi.
      const std::size_t n = theta.size();
      CHECK(x.model.gamma == theta[n - 4]);
      CHECK(x.h == theta[n - 3]);
      CHECK(x.delta == theta[n - 2]);
      // P(.|0, 0) is the softmax of the first S logits.
      double z = 0.0;
      for (Index s = 0; s < S; ++s) z += std::exp(theta[static_cast<std::size_t>(s)]);
      CHECK(x.model.P.coeff(0, 0) == Approx(std::exp(theta[0]) / z).epsilon(1e-14));
    }
  }
}

TEST_CASE("search: theorem2 as printed in eq. 58 fails within 300 evaluations, deterministically") {
  SearchOptions o;
  o.checks = {&find_check("theorem2")};
  o.max_evaluations = 300;
  o.restart_evaluations = 150;
  o.seed = 4;
  o.threads = 1;
  const std::vector<VariantSummary> a = run_search(o);
  REQUIRE(a.size() == 8);
  CHECK(a[0].info().name == "eq58");
  CHECK(a[0].failures > 0);
  REQUIRE(a[0].first_failure.has_value());
  CHECK(run_check(find_check("theorem2"), *a[0].first_failure)[0].holds == false);
  CHECK(a[0].min_id.rfind("search:4:theorem2/", 0) == 0);
  // Every evaluation of the check is recorded for every variant (8 tasks x 300).
  CHECK(a[0].instances + a[0].skipped == 8 * 300);
  // The variants the project expects to hold do not fail here either.
  for (const VariantSummary& s : a)
    if (s.info().expected_to_hold) CHECK(s.failures == 0);
  o.threads = 2;
  require_same(a, run_search(o));
}

TEST_CASE("search: excluded and bad requests") {
  CHECK_FALSE(search_exclusion(find_check("theorem3")).empty());
  CHECK(search_exclusion(find_check("theorem2")).empty());
  SearchOptions o;
  o.checks = {&find_check("theorem3")};
  o.max_evaluations = 10;
  const auto s = run_search(o);
  REQUIRE(s.size() == 3);
  CHECK(s[0].instances + s[0].skipped == 0);
  o.max_evaluations = 0;
  CHECK_THROWS_AS(run_search(o), InputError);
}

TEST_CASE("suite: one and two threads give the same summaries") {
  SuiteOptions o;
  o.checks = parse_check_list("pdl,lemma1,ci_bounds,theorem2,lemma2");
  o.instances = 70;  // more than one block of instances
  o.builtin_instances = 2;
  o.seed = 13;
  o.threads = 1;
  const auto one = run_suite(o);
  o.threads = 2;
  require_same(one, run_suite(o));
}
