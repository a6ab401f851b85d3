// The regression corpus (proofs_check/corpus/): every saved case replays to its
// recorded verdict and slack (within Replay::value_tolerance). The recorded values are
// what the code computed when the case was saved: this is a regression test.
// Source: proofs_check/suite.cpp.
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

#include "proofs_check/certify.hpp"
#include "proofs_check/suite.hpp"

using namespace mice::proofs;

TEST_CASE("corpus: every saved case replays to its recorded verdict and slack", "[regression]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MICE_SOURCE_DIR) / "proofs_check" / "corpus";
  int cases = 0, fails = 0, searched = 0;
  std::map<std::string, int> per_check;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool descriptor = name.ends_with("-tightest.json") || name.ends_with("-failure.json");
    if (!descriptor) continue;
    const Replay r = replay(entry.path().string());
    INFO(name << ": slack " << r.outcome.slack << ", recorded " << r.recorded_slack);
    CHECK(r.same_verdict());
    CHECK(r.same_value());
    // Updates of problem 9 replay from the stored maximizer, not a new solve.
    if (uses_problem9(*r.check)) CHECK(r.instance.problem9.has_value());
    // Only statements the project does not expect to hold have counterexamples.
    if (!r.recorded_holds) CHECK_FALSE(r.check->variants[r.variant].expected_to_hold);
    ++cases;
    if (!r.recorded_holds) ++fails;
    ++per_check[r.check->name];
    if (name.find("-search-") != std::string::npos) ++searched;
  }
  CHECK(cases > 0);
  CHECK(fails > 0);     // the corpus keeps the counterexamples to printed statements
  CHECK(searched > 0);  // and instances found by the adversarial search
  for (const Check& c : registry()) {
    INFO(c.name);
    CHECK(per_check[c.name] > 0);  // every check has cases
  }
}

TEST_CASE(
    "corpus: every stored certificate is recomputed to its verdict, and every printed "
    "statement's failure is certified") {
  // Certificates are exact (proofs_check/certify.hpp), not values the code once produced.
  // The failures of eq. 15, eq. 58 (theorem2 eq15*, eq58*), eq. 72 (ci_bounds printed) and
  // eq. 66 read literally (theorem3 literal) must be certified fails; the exact
  // recomputation of the double check's slack must lie within its tolerance of the double.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MICE_SOURCE_DIR) / "proofs_check" / "corpus";
  int certified = 0, failures = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with("-tightest.json") && !name.ends_with("-failure.json")) continue;
    const Replay r = replay(entry.path().string());
    INFO(name);
    if (!certifiable(*r.check, r.variant)) {
      CHECK(r.recorded_certificate.empty());
      continue;
    }
    const Certificate c = certify(r.instance, *r.check, r.variant);
    CHECK(r.recorded_certificate == mice::name_of(c.verdict));
    const std::string variant = r.check->variants[r.variant].name;
    const bool printed_failure =
        !r.recorded_holds && ((r.check->name == "theorem2" &&
                               (variant.starts_with("eq15") || variant.starts_with("eq58"))) ||
                              (r.check->name == "ci_bounds" && variant == "printed") ||
                              (r.check->name == "theorem3" && variant == "literal"));
    if (printed_failure) {
      CHECK(c.verdict == Certified::kFails);
      ++failures;
    }
    if (c.verdict == Certified::kFails) CHECK_FALSE(r.recorded_holds);
    if (c.verdict == Certified::kHolds) CHECK(r.recorded_holds);
    const double tol = std::max(r.outcome.tolerance, 1e-12);
    CHECK(r.outcome.slack >= round_down(c.recomputed.lo) - tol);
    CHECK(r.outcome.slack <= round_up(c.recomputed.hi) + tol);
    ++certified;
  }
  CHECK(certified > 40);
  CHECK(failures >= 14);
}
