// Built-in generators: structure, determinism and parameter checks.
// Source: finite_cmdp/generators.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "finite_cmdp/generators.hpp"
#include "lib/error.hpp"

using namespace mice;
using namespace mice::cmdp;

TEST_CASE("gridworld moves as specified", "[generators]") {
  GridworldParams p;
  p.slip = 0.0;
  const Cmdp m = gridworld(p);
  auto id = [&](Index x, Index y) { return y * p.width + x; };
  // Without slip every move is deterministic; up from (1,1) reaches (1,2).
  CHECK(m.P.coeff(m.sa(id(1, 1), 0), id(1, 2)) == 1.0);
  // Left from the left wall stays put.
  CHECK(m.P.coeff(m.sa(id(0, 3), 3), id(0, 3)) == 1.0);
  // The goal is absorbing and free.
  const Index g = id(p.goal.x, p.goal.y);
  for (Index a = 0; a < 4; ++a) {
    CHECK(m.P.coeff(m.sa(g, a), g) == 1.0);
    CHECK(m.R(g, a) == 0.0);
  }
  // Entering the goal pays goal_reward; hazards cost their cost in every action.
  CHECK(m.R(id(5, 0), 1) == p.goal_reward);
  CHECK(m.C(id(3, 1), 2) == 1.0);
  CHECK(m.C(id(0, 0), 0) == 0.0);

  // With slip, the perpendicular moves get slip / 2 each.
  GridworldParams q;
  q.slip = 0.2;
  const Cmdp n = gridworld(q);
  CHECK(n.P.coeff(n.sa(id(3, 3), 0), id(3, 4)) == Approx(0.8));
  CHECK(n.P.coeff(n.sa(id(3, 3), 0), id(4, 3)) == Approx(0.1));
  CHECK(n.P.coeff(n.sa(id(3, 3), 0), id(2, 3)) == Approx(0.1));
}

TEST_CASE("garnet: same seed same model, b successors per pair", "[generators]") {
  GarnetParams p;
  p.states = 30;
  p.branching = 4;
  p.seed = 17;
  const Cmdp a = garnet(p), b = garnet(p);
  CHECK((Mat(a.P) - Mat(b.P)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a.C - b.C).cwiseAbs().maxCoeff() == 0.0);
  CHECK(a.threshold == b.threshold);
  for (Index row = 0; row < a.P.rows(); ++row) CHECK(a.P.row(row).nonZeros() == 4);
  p.seed = 18;
  CHECK((Mat(garnet(p).P) - Mat(a.P)).cwiseAbs().maxCoeff() > 0.0);
}

TEST_CASE("generators reject bad parameters", "[generators]") {
  GridworldParams g;
  g.slip = 1.5;
  CHECK_THROWS_WITH(gridworld(g), "slip: must be in [0, 1], got 1.5");
  g = GridworldParams{};
  g.gamma = 1.0;
  CHECK_THROWS_WITH(gridworld(g), "gamma: must be in [0, 1), got 1");
  g = GridworldParams{};
  g.threshold = NAN;
  CHECK_THROWS_WITH(gridworld(g), "threshold: must be a finite number, got nan");
  g = GridworldParams{};
  g.hazards.push_back({99, 0, 1.0});
  CHECK_THROWS_WITH(gridworld(g), Catch::Contains("hazards[6]"));
  GarnetParams r;
  r.branching = 0;
  CHECK_THROWS_WITH(garnet(r), Catch::Contains("branching"));
  ChainParams c;
  c.n = 1;
  CHECK_THROWS_WITH(chain(c), Catch::Contains("n"));
}
