// `mice demo` (what `make run` runs): the teaching gridworld, solved exactly.
#include <iostream>

#include "apps/commands.hpp"
#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/optimal.hpp"
#include "lib/table.hpp"
#include "proofs_check/suite.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// Draws the grid top row first: S start, G goal, # hazard, arrows for the most
// probable action of `pi`.
void draw_grid(const GridworldParams& p, const Policy& pi, std::ostream& out) {
  const char* arrows[4] = {"^", ">", "v", "<"};
  for (Index y = p.height - 1; y >= 0; --y) {
    out << "    ";
    for (Index x = 0; x < p.width; ++x) {
      const Index s = y * p.width + x;
      bool hazard = false;
      for (const Cell& h : p.hazards) hazard = hazard || (h.x == x && h.y == y);
      Index a = 0;
      pi.row(s).maxCoeff(&a);
      std::string cell = arrows[a];
      if (x == p.goal.x && y == p.goal.y) cell = "G";
      out << (hazard ? "#" : " ") << cell << (hazard ? "#" : " ");
    }
    out << "\n";
  }
}

int run_demo() {
  // The teaching model: a 7 x 5 grid whose short route crosses a hazard band.
  const GridworldParams params;
  const Cmdp m = gridworld(params);
  std::cout << "Teaching gridworld " << params.width << "x" << params.height
            << ": start (0,0), goal (" << params.goal.x << "," << params.goal.y
            << "), hazards #, slip " << params.slip << ", gamma " << m.gamma
            << ", cost threshold d = " << m.threshold << "\n\n";

  // Exact solutions: uniform policy, reward-optimal, least-cost, constrained optimum.
  const Evaluation uniform = evaluate(m, uniform_policy(m));
  const OptimalSolution greedy = max_reward(m);
  const Policy greedy_pi = deterministic_policy(m, greedy.actions);
  const Evaluation greedy_eval = evaluate(m, greedy_pi);
  const OptimalSolution least = min_cost(m);
  const Evaluation least_eval = evaluate(m, deterministic_policy(m, least.actions));
  const ConstrainedOptimum opt = constrained_optimum(m);

  TextTable table({"policy", "J_R", "J_C", "J_C <= d", "residual"});
  auto row = [&](const std::string& name, double jr, double jc, double res) {
    table.add_row(
        {name, fmt_g(jr, 6), fmt_g(jc, 6), jc <= m.threshold + 1e-9 ? "yes" : "no", fmt_g(res, 2)});
  };
  row("uniform random", uniform.J_R, uniform.J_C, uniform.report.residual);
  row("reward-optimal (unconstrained)", greedy_eval.J_R, greedy_eval.J_C,
      greedy_eval.report.residual);
  row("least-cost", least_eval.J_R, least_eval.J_C, least_eval.report.residual);
  row("constrained optimum", opt.J_R, opt.J_C, opt.report.residual);
  table.print(std::cout);
  std::cout << "\nconstrained optimum: lambda* = " << fmt_g(opt.lambda, 6)
            << ", mixes two deterministic policies with occupancy weight "
            << fmt_g(opt.weight_low, 6) << " (" << opt.oracle_calls
            << " policy-iteration solves)\n";

  std::cout << "\nreward-optimal policy (crosses the hazards):\n";
  draw_grid(params, greedy_pi, std::cout);
  std::cout << "\nconstrained optimal policy (most probable action):\n";
  draw_grid(params, opt.policy, std::cout);

  // The paper's statements checked exactly on a small default suite.
  proofs::SuiteOptions suite;
  suite.instances = 60;
  suite.builtin_instances = 4;
  std::cout << "\nThe paper's statements against exact solutions (" << suite.instances
            << " random + " << suite.builtin_instances
            << " built-in instances; docs/theory.md explains each line; the full run is\n"
               "`mice prove --instances 1000`):\n\n";
  proofs::print_table(proofs::run_suite(suite), std::cout);
  return 0;
}

void add_demo_command(CLI::App& root, Action& action) {
  auto* demo =
      root.add_subcommand("demo", "the teaching demo: a gridworld with hazards, solved exactly");
  demo->callback([&action] { action = run_demo; });
}

}  // namespace

MICE_COMMAND(10, add_demo_command);

}  // namespace mice::app
