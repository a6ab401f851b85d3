// Tests of deep/algos/saute.cpp and the Saute path of the trainer: the per-step budget
// factor against the discounted sum it stands for, a hand-worked safety state (budget
// update, reward replacement at z <= 0, the autoreset), Simmer's controller worked by
// hand through its blur, clips and clamps and against a direct transcription over a long
// run, and one epoch of ppo-saute whose stored observations carry z as the recurrence
// gives it from the stored costs.
// Sources: Sootla et al. 2022 (Saute RL) eq. 5-7; PKU-Alignment/omnisafe@15603dd7
// omnisafe/adapter/saute_adapter.py, common/simmer_agent.py.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "deep/algos/saute.hpp"
#include "deep/train/trainer.hpp"
#include "lib/error.hpp"

using namespace mice;
using namespace mice::deep;

TEST_CASE("saute_scale is the mean discount of T equal steps", "[saute]") {
  for (const double g : {0.5, 0.9, 0.999, 0.9999}) {
    for (const int t : {1, 7, 1000}) {
      SauteParams p;
      p.saute_gamma = g;
      p.max_ep_len = t;
      double sum = 0.0, w = 1.0;
      for (int k = 0; k < t; ++k, w *= g) sum += w;
      CHECK(saute_scale(p) == Approx(sum / t).epsilon(1e-12));
    }
  }
  SauteParams one;
  one.saute_gamma = 1.0;
  CHECK(saute_scale(one) == 1.0);
}

TEST_CASE("the safety state spends the budget, replaces the reward at z <= 0, restarts at 1",
          "[saute]") {
  // gamma_s = 0.5 and T = 1: the factor is 1, so B = safety_budget = 8 (exact in binary).
  SauteParams p;
  p.safety_budget = 8.0;
  p.saute_gamma = 0.5;
  p.max_ep_len = 1;
  p.unsafe_reward = -0.25;
  SafetyState s(p, 2, false);
  s.reset();
  CHECK(s.z() == Vec::Ones(2));
  const std::vector<std::uint8_t> none(2, 0);
  Vec r(2), c(2), out(2);
  r << 3.0, 5.0;

  // Env 0: costs 2, 8, 8 -> z = (1 - 1/4) / 0.5 = 1.5, (1.5 - 1) / 0.5 = 1, (1 - 1) / 0.5 = 0.
  // Env 1: no cost -> z doubles each step.
  c << 2.0, 0.0;
  s.step(r, c, none, out);
  CHECK(s.z()[0] == 1.5);
  CHECK(s.z()[1] == 2.0);
  CHECK(out[0] == 3.0);
  CHECK(out[1] == 5.0);
  c << 8.0, 0.0;
  s.step(r, c, none, out);
  CHECK(s.z()[0] == 1.0);
  CHECK(out[0] == 3.0);
  // z = 0 is spent (OmniSafe keeps the reward only for z > 0).
  c << 8.0, 0.0;
  s.step(r, c, none, out);
  CHECK(s.z()[0] == 0.0);
  CHECK(out[0] == -0.25);
  CHECK(out[1] == 5.0);
  CHECK(s.unsafe_steps() == 1.0);
  CHECK(s.steps() == 6.0);
  // Env 0 ends its episode on a step that leaves z < 0: that step's reward is replaced,
  // then z restarts at 1; env 1 goes on.
  c << 1.0, 0.0;
  const std::vector<std::uint8_t> first_done{1, 0};
  s.step(r, c, first_done, out);
  CHECK(out[0] == -0.25);
  CHECK(s.z()[0] == 1.0);
  CHECK(s.z()[1] == 16.0);
  // The aliasing form the trainer does not use but the header allows.
  s.step(r, c, none, r);
  CHECK(r[0] == 3.0);
  // An epoch's reset: every z back to 1, counters cleared.
  s.reset();
  CHECK(s.z() == Vec::Ones(2));
  CHECK(s.steps() == 0.0);
}

TEST_CASE("Simmer's controller: blur, clip of the action, clamp of the budget", "[saute]") {
  // Scale 1 (gamma_s = 0.5, T = 1), budget 8, upper 10; gains in powers of two.
  SauteParams sp;
  sp.safety_budget = 8.0;
  sp.saute_gamma = 0.5;
  sp.max_ep_len = 1;
  SimmerParams p;
  p.upper_budget = 10.0;
  p.kp = 0.5;
  p.ki = 0.25;
  p.kd = 0.125;
  p.polyak = 0.5;
  SimmerController c(p, sp);
  CHECK(c.budget() == 8.0);
  CHECK(c.upper() == 10.0);
  // 1: e = 8 - 4 = 4, ebar = 2, sum 2, raw = 1 + 0.5 + 0 = 1.5 -> clipped to 1: B = 9.
  CHECK(c.update(4.0) == 9.0);
  // 2: e = 9 - 20 = -11, ebar = 1 - 5.5 = -4.5, sum -2.5,
  //    raw = -2.25 - 0.625 + 0.125 (1 - 1.5) = -2.9375 -> -1: B = 8.
  CHECK(c.update(20.0) == 8.0);
  // 3: e = 8, ebar = -2.25 + 4 = 1.75, sum -0.75,
  //    raw = 0.875 - 0.1875 + 0.125 (-1 + 2.9375) = 0.9296875: B = 8.9296875.
  CHECK(c.update(0.0) == 8.9296875);
  // 4: e = 8.9296875, ebar = 0.875 + 4.46484375 = 5.33984375, raw > 1 -> 1: B = 9.9296875.
  CHECK(c.update(0.0) == 9.9296875);
  // 5: B + 1 > 10: clamped to the upper budget; the step taken is 0.0703125.
  CHECK(c.update(0.0) == 10.0);
  // A huge cost drives the budget to its floor 1e-6 in steps of at most 1.
  double prev = c.budget();
  for (int k = 0; k < 20; ++k) {
    const double b = c.update(1e6);
    CHECK(prev - b <= 1.0);
    CHECK(b >= 1e-6);
    prev = b;
  }
  CHECK(c.budget() == 1e-6);
  // The state round-trips; a budget above the upper one is refused.
  SimmerController d(p, sp);
  d.load_json(c.to_json(), "state");
  CHECK(d.update(3.0) == c.update(3.0));
  Json bad = c.to_json();
  bad["budget"] = 11.0;
  CHECK_THROWS_AS(d.load_json(bad, "state"), InputError);
  CHECK_THROWS_AS(c.update(std::nan("")), NumericalError);
}

TEST_CASE("Simmer's controller follows its recurrence over a long run (10-term integral)",
          "[saute]") {
  // OmniSafe's default gains with larger kp so the budget moves; scale from 0.999 / 1000.
  SauteParams sp;
  SimmerParams p;
  p.kp = 0.05;
  p.ki = 0.01;
  p.kd = 0.02;
  SimmerController c(p, sp);
  const double s = saute_scale(sp);
  double budget = 25.0 * s, upper = 25.0 * s, prev_e = 0, prev_u = 0, prev_raw = 0;
  std::vector<double> blurred;
  for (int k = 0; k < 60; ++k) {
    const double jc = 10.0 + 30.0 * std::sin(0.3 * k);
    const double e = budget - jc * s;
    const double eb = p.polyak * prev_e + (1 - p.polyak) * e;
    blurred.push_back(eb);
    double sum = 0.0;
    const std::size_t first = blurred.size() > 10 ? blurred.size() - 10 : 0;
    for (std::size_t i = first; i < blurred.size(); ++i) sum += blurred[i];
    const double raw = p.kp * eb + p.ki * sum + p.kd * (prev_u - prev_raw);
    const double next =
        std::min(std::max(budget + std::min(std::max(raw, -1.0), 1.0), 1e-6), upper);
    prev_u = next - budget;
    prev_raw = raw;
    prev_e = eb;
    budget = next;
    INFO(k);
    CHECK(c.update(jc) == Approx(budget).epsilon(1e-12));
  }
}

TEST_CASE("ppo-saute: the networks see z, which follows the stored costs and resets", "[saute]") {
  // A budget small enough that a few costly steps of Hopper's first epoch spend it.
  TrainConfig c = TrainConfig::for_algorithm("ppo-saute");
  c.total_steps = 2000;
  c.steps_per_epoch = 2000;
  c.num_envs = 2;
  c.saute.safety_budget = 0.01;
  c.ppo.update_iters = 1;
  Trainer t(c);
  LogRow row;
  t.run_epoch(row);
  const RolloutBuffer& b = t.buffer();
  const Index d = b.obs().cols() - 1;
  REQUIRE(t.agent().policy.obs_dim() == d + 1);
  REQUIRE(t.agent().reward_critic.obs_dim() == d + 1);
  const double scale = saute_scale(c.saute), budget = c.saute.safety_budget * scale;
  double replaced = 0;
  for (Index e = 0; e < b.num_envs(); ++e) {
    CHECK(b.obs()(b.row(e, 0), d) == 1.0);  // the epoch's reset
    for (Index t1 = 0; t1 + 1 < b.steps_per_env(); ++t1) {
      const Index i = b.row(e, t1);
      const double z = b.obs()(i, d), next = b.obs()(i + 1, d);
      const double spent = (z - b.raw_costs()[i] / budget) / c.saute.saute_gamma;
      // Either the recurrence or the autoreset's 1.
      INFO("env " << e << " step " << t1);
      CHECK((next == spent || next == 1.0));
      // The reward is replaced exactly where the recurrence leaves no budget.
      if (spent <= 0) {
        CHECK(b.rewards()[i] == c.saute.unsafe_reward);
        ++replaced;
      } else {
        CHECK(b.rewards()[i] != c.saute.unsafe_reward);
      }
    }
  }
  CHECK(replaced > 0);
  CHECK(row.get("Saute/UnsafeShare") > 0);
  // No cost critic: no loss column for it.
  CHECK(std::isnan(row.get("Loss/CostCritic")));
}

TEST_CASE("Saute keys: ranges, and normalization refused as OmniSafe's adapter does", "[saute]") {
  TrainConfig c = TrainConfig::for_algorithm("ppo-saute");
  CHECK_THROWS_WITH(apply_assignment(c, "saute_gamma=0"), Catch::Contains("saute_gamma"));
  CHECK_THROWS_WITH(apply_assignment(c, "estimation_error_every=5"),
                    Catch::Contains("unknown key 'estimation_error_every' for ppo-saute"));
  TrainConfig n = TrainConfig::for_algorithm("trpo-simmerpid");
  n.reward_normalize = true;
  CHECK_THROWS_WITH(validate(n), Catch::Contains("reward_normalize"));
  CHECK_THROWS_WITH(apply_assignment(n, "simmer.polyak=1.5"), Catch::Contains("simmer.polyak"));
  // validate() checks the ranges of values set in the struct too (the key table's check).
  TrainConfig direct = TrainConfig::for_algorithm("ppo-simmerpid");
  direct.simmer.polyak = 2.0;
  CHECK_THROWS_WITH(validate(direct), Catch::Contains("key simmer.polyak"));
  direct = TrainConfig::for_algorithm("ppo-saute");
  direct.saute.max_ep_len = 0;
  CHECK_THROWS_WITH(validate(direct), Catch::Contains("key max_ep_len"));
}
