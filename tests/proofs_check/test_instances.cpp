// Instance sources: determinism, ranges, and the instance file round trip.
// Source: proofs_check/instance.cpp, proofs_check/suite.cpp.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <optional>

#include "lib/error.hpp"
#include "proofs_check/suite.hpp"
#include "tests/proofs_check/fixtures.hpp"

using namespace mice;
using namespace mice::proofs;

namespace {

// A fresh folder under the system temp directory.
std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mice_proofs_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace

TEST_CASE("random instances are deterministic, valid and keep c^I in [0, h/2]") {
  for (std::uint64_t i = 0; i < 50; ++i) {
    const Instance a = random_instance(3, i), b = random_instance(3, i);
    CHECK(a.id == b.id);
    CHECK(a.model.P.isApprox(b.model.P, 0.0));
    CHECK(a.pi == b.pi);
    CHECK(a.pi_next == b.pi_next);
    CHECK(a.intrinsic == b.intrinsic);
    CHECK_NOTHROW(validate(a, a.id));
    CHECK(a.intrinsic.minCoeff() >= 0.0);
    CHECK(a.intrinsic.maxCoeff() <= a.h / 2);
  }
  // Other seeds, other policies (of other sizes, too: compare shapes before entries).
  const RowMat p3 = random_instance(3, 0).pi, p4 = random_instance(4, 0).pi;
  CHECK_FALSE((p3.rows() == p4.rows() && p3.cols() == p4.cols() && p3 == p4));
}

TEST_CASE("built-in instances use the gridworld and the chain") {
  CHECK(builtin_instance(1, 0).model.num_states == 35);
  CHECK(builtin_instance(1, 1).model.num_states == 10);
  CHECK_NOTHROW(validate(builtin_instance(1, 2), "builtin"));
}

TEST_CASE("a saved case replays to the same outcome") {
  const std::string dir = temp_dir("roundtrip");
  const Instance x = random_instance(9, 4);
  const Check& c = find_check("theorem1");
  const Outcome o = run_check(c, x)[1];
  const std::string path = save_case(x, c, 1, o, dir, "t1");
  const Replay r = replay(path);
  CHECK(r.instance.pi == x.pi);
  CHECK(r.instance.intrinsic == x.intrinsic);
  CHECK(r.check == &c);
  CHECK(r.variant == 1);
  CHECK(r.outcome.slack == o.slack);
  CHECK(r.same_verdict());
  CHECK(r.same_value());
}

TEST_CASE("a theorem2 case stores problem 9's maximizer and replays from it") {
  const std::string dir = temp_dir("problem9");
  // The first instance of the stream whose problem 9 is feasible.
  Instance x;
  std::optional<cmdp::Policy> sol;
  for (std::uint64_t k = 0; !sol; ++k) {
    x = random_instance(3, k);
    sol = problem9_maximizer(x);
  }
  const Check& c = find_check("theorem2");
  const Outcome o = run_check(c, x)[0];
  const Replay r = replay(save_case(x, c, 0, o, dir, "t2"));
  REQUIRE(r.instance.problem9.has_value());
  CHECK(*r.instance.problem9 == *sol);
  CHECK(r.outcome.slack == o.slack);
  CHECK(r.same_value());
  // The replay takes the stored maximizer: replacing it by pi_k (feasible or not) changes
  // which updates are checked, so the outcome is computed from the file, not a new solve.
  Instance y = r.instance;
  y.problem9 = y.pi_next;
  const Outcome p = run_check(c, y)[0];
  const Outcome fresh = run_check(c, x)[0];
  CHECK(fresh.slack == o.slack);
  CHECK((p.slack != o.slack || *y.problem9 == *sol));
}

TEST_CASE("corrupt or foreign instance files are input errors") {
  const std::string dir = temp_dir("corrupt");
  const Instance x = testing::one_state(0.5, 0.5, 0.1, 0.1);
  const Check& c = find_check("lemma1");
  const std::string path = save_case(x, c, 0, run_check(c, x)[0], dir, "l1");
  const auto rewrite = [&](const std::string& text) { std::ofstream(path) << text; };
  const Json good = read_json_file(path);

  rewrite("{\"format\": \"mice-proof-instance\", ");
  CHECK_THROWS_AS(replay(path), InputError);
  Json j = good;
  j["check"] = "nope";
  rewrite(j.dump());
  CHECK_THROWS_AS(replay(path), InputError);
  j = good;
  j["intrinsic"] = Json::array({Json::array({0.1})});
  rewrite(j.dump());
  CHECK_THROWS_AS(replay(path), InputError);
  j = good;
  j["format"] = "mice-cmdp";
  rewrite(j.dump());
  CHECK_THROWS_AS(replay(path), InputError);
  CHECK_THROWS_AS(replay(dir + "/missing.json"), InputError);
}
