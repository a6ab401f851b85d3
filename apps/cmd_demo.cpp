// `mice demo` (what `make run` runs): the teaching gridworld solved exactly, learned by
// the four tabular safe policy optimizers, the paper's statements checked, and the
// pictures (gnuplot PNG) written into an output folder.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/pictures.hpp"
#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"
#include "lib/table.hpp"
#include "proofs_check/suite.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// Draws the grid top row first (y = height - 1; the pictures have y = 0 at the bottom
// too): S start, G goal, # hazard, arrows for the most probable action of `pi`.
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
      if (x == p.start.x && y == p.start.y) cell = "S";
      if (x == p.goal.x && y == p.goal.y) cell = "G";
      out << (hazard ? "#" : " ") << cell << (hazard ? "#" : " ");
    }
    out << "\n";
  }
}

// The four algorithms with `p` (every field but the algorithm), one table row each.
std::vector<SafeTrainingTrace> train_all(const Cmdp& m, SafeTrainingParams p,
                                         const std::string& label, std::ostream& out) {
  std::vector<SafeTrainingTrace> traces;
  TextTable table({"algorithm", "final J_R", "final J_C", "J_C <= d", "violations"});
  for (SafeAlgorithm a : all_safe_algorithms()) {
    p.algorithm = a;
    traces.push_back(train_safe(m, p));
    const SafeTrainingTrace& t = traces.back();
    table.add_row({name_of(a), fmt_g(t.final_J_R, 4), fmt_g(t.final_J_C, 4),
                   t.final_J_C <= t.threshold ? "yes" : "no",
                   std::to_string(t.violations.back()) + " of " + std::to_string(t.J_C.size())});
  }
  out << label << ":\n";
  table.print(out);
  return traces;
}

// The small Garnet model of the theorem-3 and section-4.1 pictures.
Cmdp demo_garnet() {
  GarnetParams g;
  g.states = 20;
  g.actions = 3;
  g.branching = 3;
  g.seed = 1;
  return garnet(g);
}

int run_demo(const std::string& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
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

  // The four tabular safe policy optimizers learn from sampled episodes.
  std::cout << "\nTabular safe policy optimization from the uniform policy (200 sampled episodes "
               "per iteration,\nexact J_R and J_C only for reporting; docs/tabular.md explains "
               "each algorithm):\n\n";
  const SafeTrainingParams defaults;
  const std::vector<SafeTrainingTrace> runs =
      train_all(m, defaults, "defaults (paper h = 0.6, OmniSafe PID gains)", std::cout);
  SafeTrainingParams rescaled = defaults;
  rescaled.cost.h = 0.1;
  rescaled.pidlag.pid.kp = 1.0;
  rescaled.pidlag.pid.ki = 1.0;
  std::cout << "\n";
  const std::vector<SafeTrainingTrace> runs_rescaled =
      train_all(m, rescaled, "rescaled to this cost scale (h = 0.1, PID kp = ki = 1)", std::cout);
  std::cout << "(`mice cmdp train --algo all FILE` runs the same; add --cost h=0.1 --kp 1 "
               "--ki 1 for the second table)\n";

  // The paper's statements checked exactly on a small default suite.
  proofs::SuiteOptions suite;
  suite.instances = 60;
  suite.builtin_instances = 4;
  std::cout << "\nThe paper's statements against exact solutions (" << suite.instances
            << " random + " << suite.builtin_instances
            << " built-in instances; docs/theory.md explains each line; the full run is\n"
               "`mice prove --instances 1000`):\n\n";
  proofs::print_table(proofs::run_suite(suite), std::cout);

  // Pictures, when gnuplot is there; the demo succeeds without them.
  std::cout << "\nPictures (each with its data beside it as .csv; the recipes are plots/*.gp):\n";
  if (!plot::gnuplot_available()) {
    std::cout << "  gnuplot is not installed: pictures skipped (Debian: gnuplot-nox); the demo "
                 "is complete otherwise.\n";
  } else {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) throw InputError(out_dir, "cannot create the folder: " + ec.message());
    const std::filesystem::path dir(out_dir);
    auto path = [&](const std::string& name) { return (dir / name).string(); };
    auto said = [](const std::string& what, const std::string& where, const std::string& recipe) {
      std::cout << "  " << what << std::string(what.size() < 44 ? 44 - what.size() : 1, ' ')
                << where << "  (plots/" << recipe << ".gp)\n";
    };
    const GridPictures grid =
        draw_grid_pictures(m, opt.policy, out_dir, " (constrained optimum)", IntrinsicMapParams{});
    said("V_C of the constrained optimum", grid.value_cost, "heatmap");
    said("extrinsic cost c^E(s)", grid.cost, "heatmap");
    said("intrinsic cost c^I(s), eq. 3", grid.intrinsic, "heatmap");
    said("most likely actions over V_R", grid.actions, "heatmap");
    plot_training(runs, m.name + ": J_C and violations, defaults", path("training.png"));
    said("violation curves, defaults", path("training.png"), "curves");
    plot_training(runs_rescaled, m.name + ": J_C and violations, h = 0.1, kp = ki = 1",
                  path("training_rescaled.png"));
    said("violation curves, rescaled", path("training_rescaled.png"), "curves");
    const Cmdp g = demo_garnet();
    ConvergeParams cp;
    cp.updates = 2000000;
    plot_convergence(run_converge(g, cp),
                     g.name + ": theorem 3, " + std::to_string(cp.updates) + " updates",
                     path("convergence.png"));
    said("theorem 3: ||Q_t - Q*|| on log-log axes", path("convergence.png"), "curves");
    UnderestimationParams up;
    up.seeds = 10;
    up.updates = 200000;
    plot_underestimation(run_underestimation(g, up), up.confidence,
                         g.name + ": signed error over " + std::to_string(up.seeds) + " seeds",
                         path("underestimation.png"));
    said("section 4.1: underestimation bars", path("underestimation.png"), "bars");
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "\ndemo finished in " << fmt_g(seconds, 3) << " s\n";
  return 0;
}

}  // namespace

void add_demo_command(CLI::App& root, Action& action) {
  auto* demo = root.add_subcommand(
      "demo", "the teaching demo: a gridworld with hazards, solved exactly and learned; pictures");
  auto out = std::make_shared<std::string>("runs/demo");
  demo->add_option("--out", *out, "folder for the pictures (created if missing)")
      ->capture_default_str();
  demo->callback([&action, out] { action = [out] { return run_demo(*out); }; });
}

}  // namespace mice::app
