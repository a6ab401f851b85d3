// Tests of deep/envs/vector_env: seeding per environment, autoreset
// semantics, results bit-identical for any number of threads, and bad input.
// Source: deep/envs/vector_env.cpp, deep/envs/velocity_env.cpp.
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "deep/envs/vector_env.hpp"
#include "deep/envs/velocity_env.hpp"
#include "lib/error.hpp"
#include "lib/rng.hpp"

using namespace mice::deep;
using Catch::Matchers::Contains;
using mice::Index;
using mice::RowMat;

namespace {

// Deterministic actions in [-1, 1] for step k (the same for every run).
RowMat actions_at(Index num_envs, int act_dim, int k) {
  mice::Rng rng(mice::derive_seed(99, static_cast<std::uint64_t>(k)));
  RowMat a(num_envs, act_dim);
  for (Index i = 0; i < num_envs; ++i) {
    for (int j = 0; j < act_dim; ++j) a(i, j) = mice::uniform(rng, -1.0, 1.0);
  }
  return a;
}

// Everything a vector run produces, step by step.
struct Trace {
  std::vector<RowMat> obs, final_obs;
  std::vector<mice::Vec> rewards, costs;
  std::vector<std::vector<std::uint8_t>> terminated, truncated;
  std::vector<double> x_positions;
  int episode_ends = 0;
};

Trace run(const std::string& id, Index num_envs, int threads, int steps) {
  VectorEnv venv(id, num_envs, threads);
  venv.reset(123);
  Trace t;
  t.obs.push_back(venv.observations());
  for (int k = 0; k < steps; ++k) {
    venv.step(actions_at(num_envs, venv.act_dim(), k));
    t.obs.push_back(venv.observations());
    t.rewards.push_back(venv.rewards());
    t.costs.push_back(venv.costs());
    t.terminated.push_back(venv.terminated());
    t.truncated.push_back(venv.truncated());
    RowMat finals = RowMat::Zero(num_envs, venv.obs_dim());
    for (Index i = 0; i < num_envs; ++i) {
      if (venv.terminated()[i] || venv.truncated()[i]) {
        finals.row(i) = venv.final_observations().row(i);
        ++t.episode_ends;
      }
      t.x_positions.push_back(venv.infos()[i].x_position);
    }
    t.final_obs.push_back(finals);
  }
  return t;
}

}  // namespace

TEST_CASE("vector env: bit-identical results for 1, 2 and 4 threads", "[vector]") {
  for (const char* id : {"SafetyHopperVelocity-v1", "SafetyAntVelocity-v0"}) {
    INFO(id);
    const Trace one = run(id, 6, 1, 120);
    CHECK(one.episode_ends > 0);  // autoresets happened
    for (int threads : {2, 4}) {
      INFO(threads << " threads");
      const Trace many = run(id, 6, threads, 120);
      CHECK(many.obs == one.obs);
      CHECK(many.final_obs == one.final_obs);
      CHECK(many.rewards == one.rewards);
      CHECK(many.costs == one.costs);
      CHECK(many.terminated == one.terminated);
      CHECK(many.truncated == one.truncated);
      CHECK(many.x_positions == one.x_positions);
    }
  }
}

TEST_CASE("vector env: env i is a single env seeded derive_seed(seed, i), with autoreset",
          "[vector]") {
  const std::string id = "SafetyWalker2dVelocity-v0";
  const Index n = 3;
  VectorEnv venv(id, n, 2);
  venv.reset(123);
  std::vector<VelocityEnv> singles;
  std::vector<std::vector<double>> obs(n, std::vector<double>(17));
  for (Index i = 0; i < n; ++i) {
    singles.emplace_back(load_task(id));
    singles[i].reset(mice::derive_seed(123, static_cast<std::uint64_t>(i)), obs[i]);
    CHECK(std::vector<double>(venv.observations().row(i).begin(),
                              venv.observations().row(i).end()) == obs[i]);
  }
  // distinct seeds give distinct starts
  CHECK(venv.observations().row(0) != venv.observations().row(1));

  int ends = 0;
  for (int k = 0; k < 200; ++k) {
    const RowMat a = actions_at(n, 6, k);
    venv.step(a);
    for (Index i = 0; i < n; ++i) {
      const StepResult r =
          singles[i].step(std::vector<double>(a.row(i).begin(), a.row(i).end()), obs[i]);
      CHECK(venv.rewards()[i] == r.reward);
      CHECK(venv.costs()[i] == r.cost);
      CHECK(static_cast<bool>(venv.terminated()[i]) == r.terminated);
      if (r.terminated || r.truncated) {
        // the final observation is kept, the env restarts from its own stream
        ++ends;
        CHECK(std::vector<double>(venv.final_observations().row(i).begin(),
                                  venv.final_observations().row(i).end()) == obs[i]);
        singles[i].reset(obs[i]);
        CHECK(venv.env(i).elapsed_steps() == 0);
      }
      CHECK(std::vector<double>(venv.observations().row(i).begin(),
                                venv.observations().row(i).end()) == obs[i]);
    }
  }
  CHECK(ends > 0);
}

TEST_CASE("vector env: bad shapes and non-finite actions are rejected before stepping",
          "[vector]") {
  VectorEnv venv("SafetySwimmerVelocity-v1", 4, 2);
  venv.reset(1);
  const RowMat before = venv.observations();
  CHECK_THROWS_WITH(venv.step(RowMat::Zero(3, 2)), Contains("expected 4 x 2"));
  CHECK_THROWS_WITH(venv.step(RowMat::Zero(4, 3)), Contains("expected 4 x 2"));
  RowMat bad = RowMat::Zero(4, 2);
  bad(2, 1) = std::nan("");
  CHECK_THROWS_WITH(venv.step(bad), Contains("entry (2, 1) is not finite"));
  CHECK(venv.observations() == before);
  for (Index i = 0; i < 4; ++i) CHECK(venv.env(i).elapsed_steps() == 0);

  CHECK_THROWS_AS(VectorEnv("SafetySwimmerVelocity-v1", 0, 1), mice::InputError);
  CHECK_THROWS_AS(VectorEnv("SafetySwimmerVelocity-v1", 2, 0), mice::InputError);
  CHECK_THROWS_WITH(VectorEnv("SafetySwimmerVelocity-v9", 2, 1), Contains("unknown version"));
  // more threads than environments: clamped
  CHECK(VectorEnv("SafetySwimmerVelocity-v1", 2, 8).num_threads() == 2);
}
