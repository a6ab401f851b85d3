// `mice cmdp ...`: generate models, evaluate a policy exactly, solve for optima.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/io.hpp"
#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// Parses "x,y" or "x,y,cost" as a grid cell.
Cell parse_cell(const std::string& text, const std::string& where) {
  Cell c;
  char extra = 0;
  double x = 0, y = 0, cost = 1.0;
  const int n = std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &cost, &extra);
  if ((n != 2 && n != 3) || x != std::floor(x) || y != std::floor(y))
    throw InputError(where, "expected x,y or x,y,cost with integer x and y, got '" + text + "'");
  c.x = static_cast<Index>(x);
  c.y = static_cast<Index>(y);
  c.cost = cost;
  return c;
}

// A finite option value, or an error naming the option.
double finite(double v, const std::string& option) {
  if (!std::isfinite(v)) throw InputError(option, "must be a finite number");
  return v;
}

// Options shared by the commands that solve linear systems.
struct SolverFlags {
  SolverKind solver = SolverKind::Auto;
  SolveOptions options() const {
    SolveOptions o;
    o.solver = solver;
    return o;
  }
};

void add_solver_flag(CLI::App* cmd, SolverFlags& flags) {
  add_enum(cmd, "--solver", flags.solver, "linear solver");
}

void describe_model(Report& r, const Cmdp& m) {
  r.add("model", m.name.empty() ? std::string("(unnamed)") : m.name)
      .add("states", m.num_states)
      .add("actions", m.num_actions)
      .add("gamma", m.gamma)
      .add("threshold", m.threshold);
}

void add_generate(CLI::App& cmdp, Action& action) {
  auto* gen = cmdp.add_subcommand("generate", "write a built-in model to a file");
  gen->require_subcommand(1);

  // gridworld
  auto* grid = gen->add_subcommand("gridworld", "the teaching gridworld with hazard cells");
  struct GridArgs {
    GridworldParams p;
    std::vector<std::string> hazards;
    std::string start, goal, out;
  };
  auto g = std::make_shared<GridArgs>();
  auto& gp = g->p;
  add_integer(grid, "--width", gp.width, Index{1}, kMaxPairs, "columns (default 7)");
  add_integer(grid, "--height", gp.height, Index{1}, kMaxPairs, "rows (default 5)");
  grid->add_option("--hazard", g->hazards,
                   "hazard cell x,y[,cost] (repeat; replaces the default layout)");
  grid->add_option("--start", g->start, "start cell x,y (default 0,0)");
  grid->add_option("--goal", g->goal, "goal cell x,y (default: bottom-right)");
  grid->add_option("--slip", gp.slip, "probability of slipping sideways")->capture_default_str();
  grid->add_option("--goal-reward", gp.goal_reward, "reward on entering the goal")
      ->capture_default_str();
  grid->add_option("--step-reward", gp.step_reward, "reward of every other step")
      ->capture_default_str();
  grid->add_option("--gamma", gp.gamma, "discount in [0,1)")->capture_default_str();
  grid->add_option("--threshold", gp.threshold, "cost threshold d")->capture_default_str();
  grid->add_option("-o,--output", g->out, "model file to write")->required();
  grid->callback([&action, g] {
    action = [g] {
      GridworldParams p = g->p;
      const auto& hazards = g->hazards;
      const bool custom_size =
          p.width != GridworldParams{}.width || p.height != GridworldParams{}.height;
      if (!hazards.empty() || custom_size) {
        p.hazards.clear();
        for (std::size_t k = 0; k < hazards.size(); ++k)
          p.hazards.push_back(parse_cell(hazards[k], "--hazard[" + std::to_string(k) + "]"));
      }
      if (custom_size) p.goal = {p.width - 1, 0, 0.0};
      if (!g->start.empty()) p.start = parse_cell(g->start, "--start");
      if (!g->goal.empty()) p.goal = parse_cell(g->goal, "--goal");
      finite(p.threshold, "--threshold");
      const Cmdp m = gridworld(p);
      save_model(m, g->out);
      std::cout << "wrote " << m.name << " (" << m.num_states << " states) to " << g->out << "\n";
      return 0;
    };
  });

  // garnet
  auto* gar = gen->add_subcommand("garnet", "a random Garnet(S, A, b) model");
  struct GarnetArgs {
    GarnetParams p;
    std::optional<double> threshold;
    std::string out;
  };
  auto r = std::make_shared<GarnetArgs>();
  auto& rp = r->p;
  add_integer(gar, "--states,-S", rp.states, Index{1}, kMaxPairs, "number of states (default 50)");
  add_integer(gar, "--actions,-A", rp.actions, Index{1}, kMaxPairs,
              "number of actions (default 4)");
  add_integer(gar, "--branching,-b", rp.branching, Index{1}, kMaxPairs,
              "next states per (s, a) (default 5)");
  gar->add_option("--cost-density", rp.cost_density, "probability that c(s, a) > 0")
      ->capture_default_str();
  gar->add_option("--gamma", rp.gamma, "discount in [0,1)")->capture_default_str();
  add_integer(gar, "--seed", rp.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "random seed (default 0)");
  gar->add_option("--threshold", r->threshold,
                  "cost threshold d (default: midway between min J_C and the reward-optimal J_C)");
  gar->add_option("-o,--output", r->out, "model file to write")->required();
  gar->callback([&action, r] {
    action = [r] {
      GarnetParams p = r->p;
      if (r->threshold) p.threshold = finite(*r->threshold, "--threshold");
      const Cmdp m = garnet(p);
      save_model(m, r->out);
      std::cout << "wrote " << m.name << " (" << m.num_states << " states, d = " << m.threshold
                << ") to " << r->out << "\n";
      return 0;
    };
  });

  // chain
  auto* ch = gen->add_subcommand("chain", "a chain with a costly high-reward end");
  struct ChainArgs {
    ChainParams p;
    std::string out;
  };
  auto c = std::make_shared<ChainArgs>();
  auto& cp = c->p;
  add_integer(ch, "--n,-n", cp.n, Index{2}, kMaxPairs, "number of states (default 10)");
  ch->add_option("--slip", cp.slip, "probability the other action happens")->capture_default_str();
  ch->add_option("--gamma", cp.gamma, "discount in [0,1)")->capture_default_str();
  ch->add_option("--threshold", cp.threshold, "cost threshold d")->capture_default_str();
  ch->add_option("-o,--output", c->out, "model file to write")->required();
  ch->callback([&action, c] {
    action = [c] {
      finite(c->p.threshold, "--threshold");
      const Cmdp m = chain(c->p);
      save_model(m, c->out);
      std::cout << "wrote " << m.name << " (" << m.num_states << " states) to " << c->out << "\n";
      return 0;
    };
  });
}

void add_solve(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand("solve",
                                  "evaluate a policy exactly: J_R, J_C, residual, solver, seconds");
  struct SolveArgs {
    std::string file, policy = "uniform";
    bool json = false;
    SolverFlags flags;
  };
  auto a = std::make_shared<SolveArgs>();
  cmd->add_option("FILE", a->file, "model file")->required();
  cmd->add_option("--policy", a->policy, "'uniform' or a policy file")->capture_default_str();
  cmd->add_flag("--json", a->json, "print JSON");
  add_solver_flag(cmd, a->flags);
  cmd->callback([&action, a] {
    action = [a] {
      const SolveOptions options = a->flags.options();
      const Cmdp m = load_model(a->file);
      const Policy pi = a->policy == "uniform" ? uniform_policy(m) : load_policy(m, a->policy);
      const Evaluation e = evaluate(m, pi, options);
      Report r;
      describe_model(r, m);
      r.add("policy", a->policy)
          .add("J_R", e.J_R)
          .add("J_C", e.J_C)
          .add("feasible", e.J_C <= m.threshold)
          .add("residual", e.report.residual)
          .add("solver", name_of(e.report.solver))
          .add("fell_back", e.report.fell_back)
          .add("iterations", e.report.iterations)
          .add("seconds", e.report.seconds);
      r.print(a->json);
      return 0;
    };
  });
}

void add_optimum(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "optimum", "optimal values and the constrained optimum max J_R s.t. J_C <= d");
  struct OptimumArgs {
    std::string file, policy_out;
    bool json = false;
    SolverFlags flags;
  };
  auto a = std::make_shared<OptimumArgs>();
  cmd->add_option("FILE", a->file, "model file")->required();
  cmd->add_option("--policy-out", a->policy_out,
                  "write the constrained optimal policy to this file");
  cmd->add_flag("--json", a->json, "print JSON");
  add_solver_flag(cmd, a->flags);
  cmd->callback([&action, a] {
    action = [a] {
      const SolveOptions options = a->flags.options();
      const Cmdp m = load_model(a->file);
      const OptimalSolution best = max_reward(m, options);
      const Evaluation greedy = evaluate(m, deterministic_policy(m, best.actions), options);
      const ConstrainedOptimum opt = constrained_optimum(m, options);
      Report r;
      describe_model(r, m);
      r.add("unconstrained_J_R", greedy.J_R)
          .add("unconstrained_J_C", greedy.J_C)
          .add("min_J_C", opt.min_cost)
          .add("feasible", opt.feasible);
      if (opt.feasible) {
        r.add("J_R", opt.J_R)
            .add("J_C", opt.J_C)
            .add("lambda", opt.lambda)
            .add("mixture_weight", opt.weight_low)
            .add("oracle_calls", opt.oracle_calls)
            .add("residual", opt.report.residual);
      } else {
        r.add("status", std::string("infeasible: no policy meets J_C <= d"));
      }
      if (!a->policy_out.empty() && opt.feasible) {
        write_file_atomic(a->policy_out, policy_to_json(opt.policy).dump() + "\n");
        r.add("policy_file", a->policy_out);
      }
      r.print(a->json);
      return 0;
    };
  });
}

void add_cmdp_commands(CLI::App& root, Action& action) {
  auto* cmdp = root.add_subcommand("cmdp", "finite CMDPs: generate, solve exactly, optimize");
  cmdp->require_subcommand(1);
  add_generate(*cmdp, action);
  add_solve(*cmdp, action);
  add_optimum(*cmdp, action);
}

}  // namespace

MICE_COMMAND(20, add_cmdp_commands);

}  // namespace mice::app
