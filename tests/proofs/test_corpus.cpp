// The regression corpus (proofs_check/corpus/): every saved case replays to its
// recorded verdict.
#include <catch2/catch.hpp>
#include <filesystem>

#include "proofs_check/suite.hpp"

using namespace mice::proofs;

TEST_CASE("corpus: every saved case replays to its recorded verdict") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MICE_SOURCE_DIR) / "proofs_check" / "corpus";
  int cases = 0, fails = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool descriptor = name.ends_with("-tightest.json") || name.ends_with("-failure.json");
    if (!descriptor) continue;
    const Replay r = replay(entry.path().string());
    INFO(name << ": slack " << r.outcome.slack);
    CHECK(r.same_verdict());
    ++cases;
    if (!r.recorded_holds) ++fails;
  }
  CHECK(cases > 0);
  CHECK(fails > 0);  // the corpus keeps the counterexamples to printed statements
}
