// The key tables of the tabular learners: the defaults lie inside every range, every key
// round-trips through JSON, the shared keys (h, gamma_I, clock, the PID gains) come from
// one table each, and validate() refuses what the ranges refuse, naming the flag.
// Source: finite_cmdp/learning/qlearning.cpp, finite_cmdp/learning/experiments.cpp,
//   finite_cmdp/learning/cpo.cpp, finite_cmdp/learning/pidlag.cpp,
//   finite_cmdp/learning/episodes.cpp, finite_cmdp/learning/safe_training.cpp.
#include <catch2/catch.hpp>

#include <functional>
#include <string>

#include "finite_cmdp/learning/experiments.hpp"
#include "finite_cmdp/learning/qlearning.hpp"
#include "finite_cmdp/learning/safe_training.hpp"
#include "lib/error.hpp"
#include "tests/input_error_message.hpp"

namespace {

using namespace mice;
using namespace mice::cmdp;

// Defaults validate, and JSON out then in gives the same JSON.
template <typename P>
void check_table(const params::Table<P>& table) {
  const P defaults{};
  CHECK_NOTHROW(table.check(defaults, params::flag_name));
  P copy{};
  table.apply_json(copy, table.to_json(defaults), "round trip", "owner");
  CHECK(table.to_json(copy) == table.to_json(defaults));
}

using test::input_error_message;

bool has_key(const auto& table, const std::string& name) { return table.find(name) != nullptr; }

}  // namespace

TEST_CASE("tabular key tables: defaults in range, JSON round trips", "[cmdp][params]") {
  check_table(qlearning_table());
  check_table(lemma2_table());
  check_table(converge_table());
  check_table(underestimation_table());
  check_table(safe_training_table());
  check_table(cpo_table());
  check_table(pidlag_table());
  check_table(sampling_table());
}

TEST_CASE("shared keys come from one table each and an owner may narrow a range",
          "[cmdp][params]") {
  // h and gamma_I in every learner that has an intrinsic schedule; the clock where k counts.
  for (const std::string key : {"h", "gamma_I"}) {
    CHECK(has_key(qlearning_table(), key));
    CHECK(has_key(lemma2_table(), key));
    CHECK(has_key(converge_table(), key));
    CHECK(has_key(underestimation_table(), key));
  }
  CHECK(has_key(qlearning_table(), "clock"));
  CHECK(!has_key(lemma2_table(), "clock"));
  // gamma_I = 1 is the control run of theorem 3: refused there, accepted elsewhere.
  ConvergeParams c;
  c.gamma_I = 1.0;
  CHECK(input_error_message([&] { validate(c); }) == "--gamma-I: must be in (0, 1), got 1");
  Lemma2Params l;
  l.gamma_I = 1.0;
  CHECK_NOTHROW(validate(l));
  // The tabular trainer's kp is the controller's pid_kp with its range.
  SafeTrainingParams s;
  safe_training_table().set_text(s, "kp", "0.5", "arg", "train");
  CHECK(s.pidlag.pid.kp == 0.5);
  CHECK(input_error_message([&] {
          safe_training_table().set_text(s, "kp", "-1", "arg", "train");
        }) == "arg: key kp: must be >= 0, got -1");
  safe_training_table().set_text(s, "pid_kl", "0.05", "arg", "train");
  CHECK(s.pidlag.target_kl == 0.05);
  CHECK(s.cpo.target_kl == TabularCpoParams{}.target_kl);
}

TEST_CASE("validate of the tabular learners names the flag and the value", "[cmdp][params]") {
  QLearningParams q;
  q.alpha = 0.0;
  CHECK(input_error_message([&] { validate(q); }) == "--alpha: must be in (0, 1], got 0");
  q = QLearningParams{};
  q.episode_length = 0;
  CHECK(input_error_message([&] { validate(q); }) ==
        "--episode-length: must be in [1, 1000000000], got 0");
  q = QLearningParams{};
  q.noise_std = 0.1;
  q.target = TargetKind::Expected;
  CHECK(input_error_message([&] {
          validate(q);
        }).find("--noise: noise applies to sampled targets") == 0);
  UnderestimationParams u;
  u.seeds = 1;
  CHECK(input_error_message([&] { validate(u); }) == "--seeds: must be in [2, 1000000], got 1");
  u = UnderestimationParams{};
  u.snapshots = u.updates + 1;
  CHECK_THROWS_AS(validate(u), InputError);
  SafeTrainingParams s;
  s.cpo.exploration_floor = 1.0;
  CHECK(input_error_message([&] { validate(s); }) == "--floor: must be in [0, 1), got 1");
}
