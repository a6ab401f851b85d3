// Policy iteration against value iteration and against brute force.
// Source: finite_cmdp/optimal.cpp.
#include <catch2/catch.hpp>

#include "finite_cmdp/optimal.hpp"
#include "helpers.hpp"

using namespace mice;
using namespace mice::cmdp;
using namespace mice::cmdp::testing;

TEST_CASE("Q*_C from policy iteration equals value iteration", "[optimal]") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Cmdp m = small_garnet(seed, 15, 3, 4, 0.9);
    const OptimalSolution pi = min_cost(m);
    const OptimalSolution vi = value_iteration(m, m.C, Sense::Minimize, 1e-12);
    CHECK((pi.Q - vi.Q).cwiseAbs().maxCoeff() <= 1e-11);
    const OptimalSolution piR = max_reward(m);
    const OptimalSolution viR = value_iteration(m, m.R, Sense::Maximize, 1e-12);
    CHECK((piR.V - viR.V).lpNorm<Eigen::Infinity>() <= 1e-11);
  }
}

TEST_CASE("the optimal value satisfies the Bellman optimality equation", "[optimal]") {
  const Cmdp m = small_garnet(9, 25, 4, 3, 0.95);
  const OptimalSolution sol = min_cost(m);
  for (Index s = 0; s < m.num_states; ++s)
    CHECK(sol.Q.row(s).minCoeff() == Approx(sol.V[s]).margin(1e-12));
  CHECK((q_from_v(m, m.C, sol.V) - sol.Q).cwiseAbs().maxCoeff() <= 1e-13);
}

TEST_CASE("policy iteration beats every deterministic policy on a tiny model", "[optimal]") {
  const Cmdp m = small_garnet(4, 4, 3, 2, 0.8);
  const OptimalSolution sol = max_reward(m);
  std::vector<Index> actions(m.num_states, 0);
  // Enumerate all A^S deterministic policies; V* dominates each state-wise.
  for (Index code = 0; code < 81; ++code) {
    Index c = code;
    for (Index s = 0; s < m.num_states; ++s, c /= 3) actions[s] = c % 3;
    const Vec V = dense_values(m, deterministic_policy(m, actions), m.R);
    CHECK((V.array() <= sol.V.array() + 1e-12).all());
  }
}
