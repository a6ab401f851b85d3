// The regression corpus (proofs_check/corpus/): every saved case replays to its
// recorded verdict and slack (within Replay::value_tolerance). The recorded values are
// what the code computed when the case was saved: this is a regression test.
// Source: proofs_check/suite.cpp.
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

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
