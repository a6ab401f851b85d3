// `mice cmdp ...`: finite CMDPs. Models (generate, solve a policy exactly, optimum), the
// tabular extrinsic-intrinsic Q-learning of eq. 6 and the experiments of lemma 2, theorem
// 3 and section 4.1 (qlearn, lemma2, converge, underestimation), the tabular safe policy
// optimizers (train: CPO, PIDLag and their MICE variants), and pictures of a policy on a
// gridworld (plot-grid).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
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
#include "finite_cmdp/learning/experiments.hpp"
#include "finite_cmdp/learning/pictures.hpp"
#include "finite_cmdp/learning/safe_training.hpp"
#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "lib/rng.hpp"
#include "proofs_check/bound.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// ---- Models: generate, solve, optimum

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
  add_params(grid, gridworld_table(), gp);
  grid->add_option(
      "--hazard", g->hazards,
      "hazard cell x,y[,cost] (repeat; replaces the default layout, which a custom "
      "--width/--height scales to the grid: columns 2/7 to 4/7 of the width, rows 1-2)");
  grid->add_option("--start", g->start, "start cell x,y (default 0,0)");
  grid->add_option("--goal", g->goal, "goal cell x,y (default: bottom-right)");
  grid->add_option("-o,--output", g->out, "model file to write")->required();
  grid->callback([&action, g] {
    action = [g] {
      GridworldParams p = g->p;
      const auto& hazards = g->hazards;
      const bool custom_size =
          p.width != GridworldParams{}.width || p.height != GridworldParams{}.height;
      if (custom_size) p.goal = {p.width - 1, 0, 0.0};
      if (!g->start.empty()) p.start = parse_cell(g->start, "--start");
      if (!g->goal.empty()) p.goal = parse_cell(g->goal, "--goal");
      if (!hazards.empty()) {
        p.hazards.clear();
        for (std::size_t k = 0; k < hazards.size(); ++k)
          p.hazards.push_back(parse_cell(hazards[k], "--hazard[" + std::to_string(k) + "]"));
      } else if (custom_size) {
        // The teaching band scaled to the grid (7 x 5: columns 2-4, rows 1-2), off the
        // start and goal cells; a one-row grid gets the band in its only row.
        p.hazards.clear();
        const Index x0 = std::clamp<Index>((2 * p.width + 3) / 7, 0, p.width - 1);
        const Index x1 = std::clamp<Index>((4 * p.width + 3) / 7, x0, p.width - 1);
        const Index y0 = p.height > 1 ? 1 : 0, y1 = std::min<Index>(2, p.height - 1);
        for (Index y = y0; y <= y1; ++y)
          for (Index x = x0; x <= x1; ++x) {
            const bool start = x == p.start.x && y == p.start.y;
            const bool goal = x == p.goal.x && y == p.goal.y;
            if (!start && !goal) p.hazards.push_back({x, y, 1.0});
          }
      }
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
  add_params(gar, garnet_table(), rp, {{"states", "-S"}, {"actions", "-A"}, {"branching", "-b"}});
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
  add_params(ch, chain_table(), cp, {{"n", "-n"}});
  ch->add_option("-o,--output", c->out, "model file to write")->required();
  ch->callback([&action, c] {
    action = [c] {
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

// ---- Tabular learning: qlearn, lemma2, converge, underestimation, train
// Statistic fields of a seed statistic under `prefix`.
void add_statistic(Report& r, const std::string& prefix, const SeedStatistic& s) {
  r.add(prefix + "_mean", s.mean).add(prefix + "_ci_low", s.low).add(prefix + "_ci_high", s.high);
}

// Refuses a --plot before any work when gnuplot is missing (bad set-up: exit 2).
void require_gnuplot_for(const std::string& plot_path) {
  if (!plot_path.empty() && !plot::gnuplot_available())
    throw InputError("--plot", "gnuplot is not installed (Debian: gnuplot-nox)");
}

// An error curve as JSON arrays, and as text rows.
Json curve_json(const ErrorCurve& c) {
  return Json{{"t", c.t}, {"error", c.error}, {"rate", c.rate}};
}

void add_lemma2(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "lemma2", "check the bias recursion of lemma 2 (eq. 30) along recorded updates");
  struct Args {
    std::string file;
    Lemma2Params p;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "model file")->required();
  add_params(cmd, lemma2_table(), a->p);
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      validate(a->p);
      const Cmdp m = load_model(a->file);
      const Lemma2Result res = check_lemma2(m, a->p);
      Report r;
      r.add("model", m.name)
          .add("pairs", res.pairs)
          .add("identities_per_form", res.identities)
          .add("scale", res.scale)
          .add("tolerance_relative", kLemma2Tolerance)
          .add("max_abs_error", res.error_proof_form)
          .add("max_rel_error", res.rel_proof_form)
          .add("proof_form_holds", res.proof_form_holds)
          .add("printed_t_sampled_updates_rel_error", res.rel_printed_sampled)
          .add("printed_t_sampled_updates_holds", res.printed_sampled_holds)
          .add("printed_t_expected_updates_rel_error", res.rel_printed_expected)
          .add("printed_t_expected_updates_holds", res.printed_expected_holds)
          .add("qstar_residual", res.residual)
          .add("note",
               std::string("proof form: t_n from the target actually used; printed t_n uses "
                           "min_a' E_s'[Q_n(s',a')], an identity only when the updates use it"));
      r.print(a->json);
      return res.proof_form_holds && res.printed_expected_holds ? 0 : kExitCheckFailed;
    };
  });
}

void add_converge(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "converge",
      "theorem 3: ||Q_t - Q*_C|| of extrinsic-intrinsic Q-learning, and the gamma_I = 1 control");
  struct Args {
    std::string file, plot;
    ConvergeParams p;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "model file")->required();
  add_params(cmd, converge_table(), a->p);
  cmd->add_option("--plot", a->plot, "PNG of the error curves on log-log axes");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      ConvergeParams p = a->p;
      validate(p);
      require_gnuplot_for(a->plot);
      const Cmdp m = load_model(a->file);
      const ConvergeResult res = run_converge(m, p);
      if (!a->plot.empty())
        plot_convergence(
            res, m.name + ": theorem 3, h " + fmt_g(p.h, 3) + ", gamma_I " + fmt_g(p.gamma_I, 4),
            a->plot);
      Report r;
      r.add("model", m.name)
          .add("updates", p.updates)
          .add("initial_error", res.decaying.initial())
          .add("final_error", res.decaying.final_error())
          .add("drop", res.drop)
          .add("rate", res.decaying.rate)
          .add("converged_to_qstar_c", res.decaying_converged)
          .add("control_final_to_qstar_c", res.control_to_qc.final_error())
          .add("control_final_to_qstar_ei", res.control_to_qei.final_error())
          .add("control_rate_to_qstar_ei", res.control_to_qei.rate)
          .add("optima_gap", res.optima_gap)
          .add("control_converged_to_qstar_ei", res.control_converged_to_ei)
          .add("residual", res.residual);
      if (!a->plot.empty()) r.add("plot", a->plot);
      if (a->json) {
        Json j = r.json();
        j["decaying"] = curve_json(res.decaying);
        j["control_to_qstar_c"] = curve_json(res.control_to_qc);
        j["control_to_qstar_ei"] = curve_json(res.control_to_qei);
        std::cout << j.dump(2) << "\n";
      } else {
        r.print(false);
        TextTable table(
            {"t", "||Q-Q*_C|| (decaying)", "control ||Q-Q*_C||", "control ||Q-Q*_EI||"});
        for (std::size_t i = 0; i < res.decaying.t.size(); ++i)
          table.add_row({std::to_string(res.decaying.t[i]), fmt_g(res.decaying.error[i]),
                         fmt_g(res.control_to_qc.error[i]), fmt_g(res.control_to_qei.error[i])});
        table.print(std::cout);
      }
      return res.decaying_converged && res.control_converged_to_ei ? 0 : kExitCheckFailed;
    };
  });
}

void add_underestimation(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand("underestimation",
                                  "section 4.1: signed error of min-based Q-learning with noisy "
                                  "targets vs the extrinsic-intrinsic update");
  struct Args {
    std::string file, plot;
    UnderestimationParams p;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "model file")->required();
  add_params(cmd, underestimation_table(), a->p);
  cmd->add_option("--plot", a->plot, "PNG of the mean signed errors with their intervals");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      require_gnuplot_for(a->plot);
      UnderestimationParams p = a->p;
      validate(p);
      const Cmdp m = load_model(a->file);
      const UnderestimationResult res = run_underestimation(m, p);
      if (!a->plot.empty())
        plot_underestimation(res, p.confidence,
                             m.name + ": signed error over " + std::to_string(p.seeds) +
                                 " seeds, noise " + fmt_g(p.noise_std, 3),
                             a->plot);
      Report r;
      r.add("model", m.name)
          .add("seeds", p.seeds)
          .add("updates", p.updates)
          .add("noise", p.noise_std);
      add_statistic(r, "plain_final", res.plain_final);
      add_statistic(r, "ei_final", res.ei_final);
      add_statistic(r, "plain_during", res.plain_during);
      add_statistic(r, "ei_during", res.ei_during);
      r.add("plain_underestimates_final", res.plain_final.high < 0.0)
          .add("ei_smaller_magnitude_final",
               std::abs(res.ei_final.mean) < std::abs(res.plain_final.mean))
          .add("plain_underestimates_during", res.plain_during.high < 0.0)
          .add("ei_smaller_magnitude_during",
               std::abs(res.ei_during.mean) < std::abs(res.plain_during.mean))
          .add("residual", res.residual);
      if (!a->plot.empty()) r.add("plot", a->plot);
      if (a->json) {
        Json j = r.json();
        j["plain_final_values"] = res.plain_final.values;
        j["ei_final_values"] = res.ei_final.values;
        j["plain_during_values"] = res.plain_during.values;
        j["ei_during_values"] = res.ei_during.values;
        std::cout << j.dump(2) << "\n";
      } else {
        r.print(false);
      }
      return 0;
    };
  });
}

void add_qlearn(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "qlearn", "run extrinsic-intrinsic Q-learning (eq. 6) and compare with Q*_C");
  struct Args {
    std::string file;
    std::vector<std::string> cost;
    QLearningParams p;
    Index updates = 1000000;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "model file")->required();
  add_integer(cmd, "--updates", a->updates, Index{1}, Index{1'000'000'000'000},
              "updates (default " + std::to_string(a->updates) + ")");
  add_params(cmd, qlearning_table(), a->p);
  cmd->add_option("--cost", a->cost,
                  "cost-model key=value for --intrinsic memory (repeat), e.g. capacity=16");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      QLearningParams p = a->p;
      MemorySource source;
      for (const std::string& kv : a->cost) {
        // h and gamma_I of the learner come from --h and --gamma-I; say so, never ignore.
        const std::string key = kv.substr(0, kv.find('='));
        if (key == "h" || key == "gamma_I")
          throw InputError("--cost " + key, "set by the learner's own flag " +
                                                std::string(key == "h" ? "--h" : "--gamma-I"));
        cost::apply_assignment(source.cost, kv);
      }
      cost::validate(source.cost);
      if (source.cost.variant != cost::Variant::Paper)
        throw InputError("cost.variant", "the tabular memory source implements the paper variant");
      validate(p);
      if (a->updates < 0) throw InputError("--updates", "must be >= 0");
      const Cmdp m = load_model(a->file);
      const RowMat g = random_intrinsic_table(m, derive_seed(p.seed, 1));
      QLearner learner(m, p, &g, &source);
      const auto t0 = std::chrono::steady_clock::now();
      learner.run(a->updates);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const OptimalSolution star = min_cost(m);
      Report r;
      r.add("model", m.name)
          .add("updates", a->updates)
          .add("error_sup", (learner.Q() - star.Q).cwiseAbs().maxCoeff())
          .add("error_mean_signed", (learner.Q() - star.Q).mean())
          .add("memory_size", learner.memory_size())
          .add("seconds", seconds)
          .add("residual", star.residual);
      r.print(a->json);
      return 0;
    };
  });
}

// Summary of one safe-training run.
Report training_summary(const SafeTrainingTrace& t) {
  Report r;
  r.add("algorithm", name_of(t.algorithm))
      .add("iterations", Index(t.J_C.size()))
      .add("threshold", t.threshold)
      .add("initial_J_R", t.J_R.front())
      .add("initial_J_C", t.J_C.front())
      .add("final_J_R", t.final_J_R)
      .add("final_J_C", t.final_J_C)
      .add("final_feasible", t.final_J_C <= t.threshold)
      .add("violations", t.violations.back())
      .add("final_memory_size", t.memory_size.back());
  if (!t.cpo_case.empty()) r.add("cpo_uncertified_fallbacks", t.cpo_fallbacks);
  return r;
}

// One run as JSON: the summary and every per-iteration array.
Json training_json(const SafeTrainingTrace& t) {
  Json j = training_summary(t).json();
  j["J_R"] = t.J_R;
  j["J_C"] = t.J_C;
  j["J_C_estimated"] = t.J_C_estimated;
  j["J_EI_estimated"] = t.J_EI_estimated;
  j["violation"] = t.violation;
  j["violations_cumulative"] = t.violations;
  j["lambda"] = t.lambda;
  j["cpo_case"] = t.cpo_case;
  j["kl"] = t.kl;
  j["memory_size"] = t.memory_size;
  return j;
}

// The per-iteration table of one run.
void print_iterations(const SafeTrainingTrace& t, std::ostream& out) {
  const bool cpo = !t.cpo_case.empty();
  TextTable table({"k", "J_R", "J_C", "J_C est.", "J_EI est.", "J_C > d", "violations",
                   cpo ? "CPO case" : "lambda", "KL"});
  for (std::size_t k = 0; k < t.J_C.size(); ++k)
    table.add_row({std::to_string(k), fmt_g(t.J_R[k], 5), fmt_g(t.J_C[k], 5),
                   fmt_g(t.J_C_estimated[k], 5), fmt_g(t.J_EI_estimated[k], 5),
                   t.violation[k] ? "yes" : "no", std::to_string(t.violations[k]),
                   cpo ? t.cpo_case[k] : fmt_g(t.lambda[k], 5), fmt_g(t.kl[k], 3)});
  table.print(out);
}

// --check-bounds: the exact bounds of every update pi_k -> pi_{k+1} of a run.
std::vector<proofs::UpdateBound> training_bounds(const Cmdp& m, const SafeTrainingTrace& t) {
  std::vector<proofs::UpdateBound> out;
  for (std::size_t k = 0; k + 1 < t.policies.size(); ++k)
    out.push_back(proofs::check_update(m, t.policies[k], t.policies[k + 1], t.step_intrinsic[k],
                                       t.step_delta));
  return out;
}

// The value of form `name` of b, NaN when its premise fails.
double form_value(const proofs::UpdateBound& b, const std::string& name) {
  for (const proofs::BoundForm& f : b.forms)
    if (f.name == name) return f.applies ? f.value : NAN;
  return NAN;
}

// Updates where a form expected to hold and applying was exceeded.
Index bound_failures(const std::vector<proofs::UpdateBound>& bounds) {
  Index n = 0;
  for (const proofs::UpdateBound& b : bounds) n += b.holds() ? 0 : 1;
  return n;
}

// The bounds table of one run: exact J_C(pi_{k+1}) against every form ("-": premise fails).
void print_bounds(const std::vector<proofs::UpdateBound>& bounds, std::ostream& out) {
  std::vector<std::string> header = {"k", "J_C(pi_k+1)", "KL", "feasible 9"};
  for (const proofs::BoundForm& f : bounds.front().forms) header.push_back(f.name);
  TextTable table(header);
  for (std::size_t k = 0; k < bounds.size(); ++k) {
    const proofs::UpdateBound& b = bounds[k];
    std::vector<std::string> row = {std::to_string(k), fmt_g(b.J_C_next, 5), fmt_g(b.kl_mean, 3),
                                    b.feasible_mice ? "yes" : "no"};
    for (const proofs::BoundForm& f : b.forms)
      row.push_back(!f.applies ? "-" : fmt_g(f.value, 5) + (f.holds ? "" : " (exceeded)"));
    table.add_row(row);
  }
  table.print(out);
}

// The picture of --check-bounds: J_C(pi_{k+1}) and the bounds per update, d dashed.
void plot_bounds(const std::vector<SafeTrainingTrace>& traces,
                 const std::vector<std::vector<proofs::UpdateBound>>& bounds,
                 const std::string& title, const std::string& path) {
  std::vector<plot::Panel> panels;
  for (std::size_t r = 0; r < traces.size(); ++r) {
    plot::Panel panel;
    panel.title = name_of(traces[r].algorithm) + ": exact J_C(pi_k+1) against the bounds";
    panel.axes.x_label = "update k";
    panel.axes.y_label = "J_C";
    panel.references.push_back({"threshold d", traces[r].threshold});
    const auto series = [&](const std::string& name, const auto& value) {
      plot::Series s;
      s.name = name;
      for (std::size_t k = 0; k < bounds[r].size(); ++k) {
        const double v = value(bounds[r][k]);
        if (!std::isfinite(v)) continue;
        s.x.push_back(double(k));
        s.y.push_back(v);
      }
      if (!s.x.empty()) panel.series.push_back(s);
    };
    series("exact J_C(pi_k+1)", [](const proofs::UpdateBound& b) { return b.J_C_next; });
    for (const char* name : {"cpo_tv", "cpo_kl", "proof_supported", "eq15"})
      series(std::string("bound ") + name,
             [&](const proofs::UpdateBound& b) { return form_value(b, name); });
    panels.push_back(panel);
  }
  plot::PlotOptions o;
  o.width_px = 1000;
  o.height_px = 450 * static_cast<int>(panels.size());
  o.key = "below";
  plot::stacked_plot(panels, title, path, o);
}

void add_train(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "train",
      "tabular CPO, MICE-CPO, PIDLag or MICE-PIDLag from sampled episodes; exact J_R, J_C and "
      "constraint violations per iteration");
  struct Args {
    std::string file, algo, plot;
    SafeTrainingParams p;
    double threshold = 0.0;
    std::vector<std::string> cost;
    bool json = false, check_bounds = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "model file")->required();
  cmd->add_option("--algo", a->algo, "cpo, mice-cpo, pidlag, mice-pidlag or all")->required();
  add_params(cmd, safe_training_table(), a->p);
  auto* threshold =
      cmd->add_option("--threshold", a->threshold, "cost threshold d (default: the model's)");
  cmd->add_option("--cost", a->cost, "MICE cost-model key=value (repeat), e.g. h=0.3");
  cmd->add_option("--plot", a->plot, "PNG of J_C per iteration and cumulative violations");
  cmd->add_flag("--json", a->json, "print JSON with the per-iteration arrays");
  cmd->add_flag("--check-bounds", a->check_bounds,
                "every update against its exact worst-case bounds (mice bound); with --plot also "
                "PLOT-bounds.png; exit 1 if a bound that must hold is exceeded");
  cmd->callback([&action, a, threshold] {
    action = [a, threshold] {
      SafeTrainingParams p = a->p;
      for (const std::string& kv : a->cost) cost::apply_assignment(p.cost, kv);
      if (threshold->count() > 0) {
        if (!std::isfinite(a->threshold) || a->threshold < 0.0)
          throw InputError("--threshold", "must be finite and >= 0");
        p.threshold = a->threshold;
      }
      const std::vector<SafeAlgorithm> algos =
          a->algo == "all"
              ? all_safe_algorithms()
              : std::vector<SafeAlgorithm>{parse_enum<SafeAlgorithm>(a->algo, "--algo")};
      for (SafeAlgorithm algo : algos) {
        p.algorithm = algo;
        validate(p);
      }
      require_gnuplot_for(a->plot);
      const Cmdp m = load_model(a->file);

      std::vector<SafeTrainingTrace> traces;
      std::vector<std::vector<proofs::UpdateBound>> bounds;
      p.record_steps = a->check_bounds;
      for (SafeAlgorithm algo : algos) {
        p.algorithm = algo;
        traces.push_back(train_safe(m, p));
        if (a->check_bounds) bounds.push_back(training_bounds(m, traces.back()));
      }
      const std::string title =
          m.name + ": tabular safe policy optimization, seed " + std::to_string(p.seed);
      std::string bounds_plot;
      if (!a->plot.empty()) {
        plot_training(traces, title, a->plot);
        if (a->check_bounds) {
          const std::filesystem::path pp(a->plot);
          bounds_plot = (pp.parent_path() / (pp.stem().string() + "-bounds.png")).string();
          plot_bounds(traces, bounds, title, bounds_plot);
        }
      }
      Index exceeded = 0;
      for (const auto& b : bounds) exceeded += bound_failures(b);
      const int status = exceeded > 0 ? 1 : 0;
      const auto bounds_json = [&](std::size_t r) {
        Json arr = Json::array();
        for (std::size_t k = 0; k < bounds[r].size(); ++k) {
          Json b = proofs::to_json(bounds[r][k]);
          b["k"] = k;
          arr.push_back(b);
        }
        return arr;
      };

      if (a->json) {
        Json j = traces.size() == 1 ? training_json(traces.front()) : Json::object();
        if (a->check_bounds && traces.size() == 1) j["bounds"] = bounds_json(0);
        if (traces.size() > 1) {
          j["runs"] = Json::array();
          for (std::size_t r = 0; r < traces.size(); ++r) {
            Json run = training_json(traces[r]);
            if (a->check_bounds) run["bounds"] = bounds_json(r);
            j["runs"].push_back(run);
          }
        }
        j["model"] = m.name;
        if (!a->plot.empty()) j["plot"] = a->plot;
        if (!bounds_plot.empty()) j["bounds_plot"] = bounds_plot;
        if (a->check_bounds) j["bounds_exceeded"] = exceeded;
        std::cout << j.dump(2) << "\n";
        return status;
      }
      if (traces.size() == 1) {
        Report r = training_summary(traces.front());
        r.add("model", m.name);
        if (!a->plot.empty()) r.add("plot", a->plot);
        if (!bounds_plot.empty()) r.add("bounds_plot", bounds_plot);
        if (a->check_bounds) r.add("bounds_exceeded", exceeded);
        r.print(false);
        std::cout << "\n";
        print_iterations(traces.front(), std::cout);
        if (a->check_bounds) {
          std::cout << "\nexact J_C(pi_k+1) against the bounds of each update (- : premise "
                       "fails; docs/theory.md \"Checking your own update\"):\n";
          print_bounds(bounds.front(), std::cout);
        }
        return status;
      }
      std::vector<std::string> header = {"algorithm", "final J_R",  "final J_C",
                                         "J_C <= d",  "violations", "iterations"};
      if (a->check_bounds) header.push_back("bounds exceeded");
      TextTable table(header);
      for (std::size_t r = 0; r < traces.size(); ++r) {
        const SafeTrainingTrace& t = traces[r];
        std::vector<std::string> row = {name_of(t.algorithm),
                                        fmt_g(t.final_J_R, 6),
                                        fmt_g(t.final_J_C, 6),
                                        t.final_J_C <= t.threshold ? "yes" : "no",
                                        std::to_string(t.violations.back()),
                                        std::to_string(t.J_C.size())};
        if (a->check_bounds) row.push_back(std::to_string(bound_failures(bounds[r])));
        table.add_row(row);
      }
      std::cout << "model " << m.name << ", threshold d = " << fmt_g(traces.front().threshold, 6)
                << ", seed " << p.seed << "\n";
      table.print(std::cout);
      if (!a->plot.empty()) std::cout << "plot " << a->plot << "\n";
      if (!bounds_plot.empty()) std::cout << "bounds plot " << bounds_plot << "\n";
      return status;
    };
  });
}

// ---- Pictures: plot-grid
void add_plot_grid(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "plot-grid",
      "draw V_C of a policy, the costs c^E(s) and c^I(s) and the greedy actions of a gridworld");
  struct PlotArgs {
    std::string file, policy = "uniform", out;
    IntrinsicMapParams intrinsic;
    bool json = false;
  };
  auto a = std::make_shared<PlotArgs>();
  cmd->add_option("FILE", a->file, "gridworld model file")->required();
  cmd->add_option("--policy", a->policy,
                  "'uniform', 'optimum' (the constrained optimum) or a "
                  "policy file")
      ->capture_default_str();
  cmd->add_option("-o,--output", a->out, "folder for the PNG files (created if missing)")
      ->required();
  add_integer(cmd, "--episodes", a->intrinsic.episodes, Index{1}, Index{100'000'000},
              "episodes of the policy that fill the memory of the c^I picture (default 200)");
  add_integer(cmd, "--seed", a->intrinsic.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of those episodes (default 0)");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      const Cmdp m = load_model(a->file);
      const GridLayout g = grid_layout(m, a->file);  // not a grid: fails before any work
      if (a->intrinsic.episodes < 1) throw InputError("--episodes", "must be >= 1");

      // The policy to draw.
      Policy pi;
      if (a->policy == "uniform") {
        pi = uniform_policy(m);
      } else if (a->policy == "optimum") {
        const ConstrainedOptimum opt = constrained_optimum(m);
        if (!opt.feasible)
          throw InputError(a->file, "no policy meets J_C <= d, so there is no optimum to draw");
        pi = opt.policy;
      } else {
        pi = load_policy(m, a->policy);
      }

      // Four pictures: V_C, c^E(s) (averaged over actions), c^I(s), actions over V_R.
      std::error_code ec;
      std::filesystem::create_directories(a->out, ec);
      if (ec) throw InputError(a->out, "cannot create the folder: " + ec.message());
      const GridPictures pics = draw_grid_pictures(
          m, pi, a->out, " (" + m.name + ", policy " + a->policy + ")", a->intrinsic);
      const Evaluation e = evaluate(m, pi);
      Report r;
      r.add("model", m.name)
          .add("width", g.width)
          .add("height", g.height)
          .add("policy", a->policy)
          .add("J_R", e.J_R)
          .add("J_C", e.J_C)
          .add("value_cost_png", pics.value_cost)
          .add("cost_png", pics.cost)
          .add("intrinsic_png", pics.intrinsic)
          .add("actions_png", pics.actions)
          .add("memory_size", pics.memory_size);
      r.print(a->json);
      return 0;
    };
  });
}

}  // namespace

void add_cmdp_commands(CLI::App& root, Action& action) {
  auto* cmdp = root.add_subcommand("cmdp", "finite CMDPs: generate, solve exactly, optimize");
  cmdp->require_subcommand(1);
  add_generate(*cmdp, action);
  add_solve(*cmdp, action);
  add_optimum(*cmdp, action);
  add_qlearn(*cmdp, action);
  add_lemma2(*cmdp, action);
  add_converge(*cmdp, action);
  add_underestimation(*cmdp, action);
  add_train(*cmdp, action);
  add_plot_grid(*cmdp, action);
}

}  // namespace mice::app
