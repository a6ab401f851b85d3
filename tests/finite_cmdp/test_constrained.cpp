// The constrained optimum against brute force over deterministic policies and mixtures.
// Source: finite_cmdp/constrained.cpp, finite_cmdp/optimal.cpp.
#include <catch2/catch.hpp>

#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/optimal.hpp"
#include "helpers.hpp"

using namespace mice;
using namespace mice::cmdp;
using namespace mice::cmdp::testing;

namespace {

struct Returns {
  double J_R, J_C;
};

// J_R and J_C of every deterministic policy, by dense solves.
std::vector<Returns> all_deterministic(const Cmdp& m) {
  std::vector<Returns> out;
  Index count = 1;
  for (Index s = 0; s < m.num_states; ++s) count *= m.num_actions;
  std::vector<Index> actions(m.num_states);
  for (Index code = 0; code < count; ++code) {
    Index c = code;
    for (Index s = 0; s < m.num_states; ++s, c /= m.num_actions) actions[s] = c % m.num_actions;
    const Policy pi = deterministic_policy(m, actions);
    out.push_back({m.rho.dot(dense_values(m, pi, m.R)), m.rho.dot(dense_values(m, pi, m.C))});
  }
  return out;
}

// The LP optimum: the feasible set of occupancy measures is the convex hull of the
// deterministic ones, so the optimum lies on a segment between two of them.
double brute_force_optimum(const std::vector<Returns>& v, double d, bool& feasible) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& p : v)
    if (p.J_C <= d) best = std::max(best, p.J_R);
  for (const auto& hi : v)
    for (const auto& lo : v)
      if (hi.J_C > d && lo.J_C <= d) {
        const double theta = (d - lo.J_C) / (hi.J_C - lo.J_C);
        best = std::max(best, theta * hi.J_R + (1 - theta) * lo.J_R);
      }
  feasible = std::isfinite(best);
  return best;
}

}  // namespace

TEST_CASE("constrained optimum matches brute force and strong duality", "[constrained]") {
  int active = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Cmdp m = small_garnet(seed, 4, 3, 2, 0.85);
    const auto all = all_deterministic(m);
    double lo = 1e300, hi = -1e300;
    for (const auto& p : all) lo = std::min(lo, p.J_C), hi = std::max(hi, p.J_C);
    for (double frac : {0.1, 0.35, 0.6, 0.9, 1.1}) {
      m.threshold = lo + frac * (hi - lo);
      bool feasible = false;
      const double expected = brute_force_optimum(all, m.threshold, feasible);
      const ConstrainedOptimum opt = constrained_optimum(m);
      REQUIRE(opt.feasible == feasible);
      CHECK(opt.J_R == Approx(expected).epsilon(1e-9).margin(1e-10));
      CHECK(opt.J_C <= m.threshold + 1e-9);
      // Complementary slackness: lambda* (J_C - d) = 0.
      CHECK(std::abs(opt.lambda * (opt.J_C - m.threshold)) <= 1e-8 * std::max(1.0, opt.lambda));
      // Strong duality: every deterministic policy's Lagrangian is below J_R*.
      for (const auto& p : all) CHECK(p.J_R - opt.lambda * (p.J_C - m.threshold) <= opt.J_R + 1e-9);
      validate_policy(m, opt.policy);
      if (opt.lambda > 0) ++active;
    }
  }
  CHECK(active > 10);  // the constraint binds in most of the cases above
}

TEST_CASE("an unreachable threshold is reported infeasible", "[constrained]") {
  Cmdp m = small_garnet(5, 6, 2, 3, 0.9);
  const double least = m.rho.dot(min_cost(m).V);
  if (least <= 1e-6) m.C.array() += 0.1;  // make every policy costly
  const double least2 = m.rho.dot(min_cost(m).V);
  m.threshold = 0.5 * least2;
  const ConstrainedOptimum opt = constrained_optimum(m);
  CHECK_FALSE(opt.feasible);
  CHECK(opt.min_cost == Approx(least2).epsilon(1e-12));
}

TEST_CASE("the mixed stationary policy attains the mixture of the two returns", "[constrained]") {
  const Cmdp m = gridworld(GridworldParams{});
  const ConstrainedOptimum opt = constrained_optimum(m);
  REQUIRE(opt.feasible);
  REQUIRE(opt.lambda > 0);
  const Evaluation lo = evaluate(m, deterministic_policy(m, opt.policy_low));
  const Evaluation hi = evaluate(m, deterministic_policy(m, opt.policy_high));
  const double theta = opt.weight_low;
  CHECK(opt.J_R == Approx(theta * lo.J_R + (1 - theta) * hi.J_R).epsilon(1e-10));
  CHECK(opt.J_C == Approx(m.threshold).epsilon(1e-10));
}
