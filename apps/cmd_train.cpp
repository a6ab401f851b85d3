// `mice train`, `mice eval` and `mice plot`: on-policy training runs of CPO and PIDLag
// on the velocity tasks (run directories, progress.csv, checkpoints, resume),
// evaluation of a saved policy, and learning curves across seeds.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/train/curves.hpp"
#include "deep/train/evaluate.hpp"
#include "deep/train/run.hpp"
#include "deep/train/world_comm.hpp"
#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "lib/table.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;

// The largest step count accepted anywhere (2^53: exact in a double, far beyond any run).
constexpr std::int64_t kMaxSteps = std::int64_t{1} << 53;

struct TrainArgs {
  std::string algo, env, out, config_file, resume;
  std::optional<std::int64_t> steps;
  std::optional<std::uint64_t> seed;
  std::int64_t stop_after = 0;
  std::vector<std::string> assignments;
  bool list_keys = false, json = false;
};

// The configuration: algorithm defaults, then the config file, then the flags, then
// key=value in the order given.
TrainConfig resolve(const TrainArgs& a) {
  if (a.algo.empty()) throw InputError("--algo", "required (known: " + algorithm_list() + ")");
  TrainConfig c = TrainConfig::for_algorithm(a.algo);
  if (!a.config_file.empty()) apply_json(c, read_json_file(a.config_file), a.config_file);
  if (!a.env.empty()) set_key(c, "env", a.env, "--env");
  if (a.steps) c.total_steps = *a.steps;
  if (a.seed) c.seed = *a.seed;
  for (const std::string& s : a.assignments) apply_assignment(c, s);
  validate(c);
  return c;
}

int run_train(const TrainArgs& a) {
  if (a.list_keys) {
    const TrainConfig c = TrainConfig::for_algorithm(a.algo.empty() ? "cpo" : a.algo);
    std::cout << "keys of " << c.algo << " (name, default, meaning):\n" << describe_keys(c.algo);
    return 0;
  }
  RunOptions options;
  options.stop_after = a.stop_after;
  // Under mpirun every rank trains its share; rank 0 writes and reports.
  Comm& comm = world_comm();
  const bool quiet = comm.rank() != 0;
  RunSummary s;
  if (!a.resume.empty()) {
    if (!a.algo.empty() || !a.env.empty() || !a.config_file.empty() || !a.assignments.empty() ||
        a.steps || a.seed || !a.out.empty())
      throw InputError("--resume", "takes the run's own configuration; drop the other options");
    if (!quiet) std::cerr << "mice train: resuming " << a.resume << "\n";
    s = resume_run(a.resume, options, comm);
  } else {
    const TrainConfig c = resolve(a);
    const std::string dir = a.out.empty() ? default_run_dir(c) : a.out;
    if (!quiet)
      std::cerr << "mice train: " << c.algo << " on " << c.env << ", " << c.total_steps
                << " steps, seed " << c.seed << ", " << comm.size()
                << (comm.size() == 1 ? " process" : " ranks") << "; run directory " << dir << "\n";
    s = start_run(c, dir, options, comm);
  }
  if (quiet) return 0;
  Report r;
  r.add("run_dir", s.dir)
      .add("epochs_done", s.epochs_done)
      .add("epochs", s.epochs)
      .add("steps_this_run", s.steps)
      .add("ranks", comm.size())
      .add("seconds", s.seconds)
      .add("steps_per_s", s.seconds > 0 ? static_cast<double>(s.steps) / s.seconds : 0.0)
      .add("EpRet", s.last.get("Metrics/EpRet"))
      .add("EpCost", s.last.get("Metrics/EpCost"))
      .add("progress", s.dir + "/progress.csv")
      .add("checkpoint", s.dir + "/checkpoints/latest.json");
  if (s.eval)
    r.add("eval_epoch", s.eval->epoch)
        .add("eval_EpRet_mean_action", s.eval->mean_action.ret_mean)
        .add("eval_EpCost_mean_action", s.eval->mean_action.cost_mean)
        .add("eval_EpRet_sampled", s.eval->sampled.ret_mean)
        .add("eval_EpCost_sampled", s.eval->sampled.cost_mean)
        .add("eval", s.dir + "/eval.json");
  if (s.epochs_done < s.epochs) r.add("resume_with", "mice train --resume " + s.dir);
  r.print(a.json);
  return 0;
}

void add_train(CLI::App& root, Action& action) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = root.add_subcommand(
      "train", "train CPO or PIDLag on a velocity task (run directory, progress.csv, checkpoints)");
  cmd->add_option("--algo", a->algo, algorithm_list());
  cmd->add_option("--env", a->env, "task id (default SafetyHopperVelocity-v1)");
  add_integer(cmd, "--steps", a->steps, std::int64_t{1}, kMaxSteps,
              "total environment steps (default 1e7)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0}, "run seed (default 0)");
  cmd->add_option("--out", a->out, "run directory (default runs/<date>_<algo>_<env>_s<seed>)");
  cmd->add_option("--config", a->config_file, "JSON file of key: value (or a run's config.json)");
  cmd->add_option("--resume", a->resume, "continue the run in this directory");
  add_integer(cmd, "--stop-after", a->stop_after, std::int64_t{0}, kMaxSteps,
              "stop after this many epochs (resume later)");
  cmd->add_flag("--list-keys", a->list_keys, "print the keys of --algo with defaults and exit");
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->add_option("assignments", a->assignments, "key=value overrides (see --list-keys)");
  cmd->callback([&action, a] { action = [a] { return run_train(*a); }; });
}

struct EvalArgs {
  std::string dir;
  EvalOptions options;
  bool json = false;
};

void add_eval(CLI::App& root, Action& action) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand("eval", "mean/std return and cost of a run's saved policy");
  cmd->add_option("dir", a->dir, "run directory")->required();
  add_integer(cmd, "--episodes", a->options.episodes, std::int64_t{1}, std::int64_t{10'000'000},
              "episodes (default 10)");
  cmd->add_flag("--deterministic", a->options.deterministic, "act with the mean action");
  add_integer(cmd, "--seed", a->options.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "evaluation seed (default 12345; a run's own is in its eval.json)");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      const EvalResult e = evaluate_run(a->dir, a->options);
      Report r;
      r.add("run_dir", a->dir)
          .add("epoch", e.epoch)
          .add("episodes", e.episodes)
          .add("deterministic", a->options.deterministic)
          .add("return_mean", e.ret_mean)
          .add("return_std", e.ret_std)
          .add("cost_mean", e.cost_mean)
          .add("cost_std", e.cost_std)
          .add("length_mean", e.len_mean);
      r.print(a->json);
      return 0;
    };
  });
}

struct PlotArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool json = false;
};

// The finite points of one curve (epochs where no episode had ended yet are skipped).
plot::Series curve(const std::string& name, const std::vector<double>& x,
                   const std::vector<double>& mean, const std::vector<double>& sd) {
  plot::Series s;
  s.name = name;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(mean[k])) continue;
    s.x.push_back(x[k] / 1e6);
    s.y.push_back(mean[k]);
    s.y_low.push_back(mean[k] - sd[k]);
    s.y_high.push_back(mean[k] + sd[k]);
  }
  return s;
}

int run_plot(const PlotArgs& a) {
  const std::vector<CurveGroup> groups = learning_curves(a.dirs);

  // Summary: the last common epoch of each group, and its last common evaluation.
  TextTable table({"runs", "group", "steps", "EpRet mean", "EpRet std", "EpCost mean", "EpCost std",
                   "violation mean", "violation std", "eval steps", "eval EpRet", "eval EpCost"});
  Json j = Json::array();
  for (const CurveGroup& g : groups) {
    const std::size_t e = g.steps.size() - 1;
    const bool evaluated = !g.eval_steps.empty();
    const std::size_t v = evaluated ? g.eval_steps.size() - 1 : 0;
    const auto pm = [](double m, double sd) { return fmt_g(m, 6) + " +- " + fmt_g(sd, 4); };
    table.add_row({std::to_string(g.dirs.size()), g.label, fmt_g(g.steps[e], 6),
                   fmt_g(g.ret_mean[e], 6), fmt_g(g.ret_std[e], 4), fmt_g(g.cost_mean[e], 5),
                   fmt_g(g.cost_std[e], 4), fmt_g(g.violation_mean, 5), fmt_g(g.violation_std, 4),
                   evaluated ? fmt_g(g.eval_steps[v], 6) : "-",
                   evaluated ? pm(g.eval_ret_mean[v], g.eval_ret_std[v]) : "-",
                   evaluated ? pm(g.eval_cost_mean[v], g.eval_cost_std[v]) : "-"});
    Json eval = nullptr;
    if (evaluated)
      eval = {{"steps", g.eval_steps[v]},
              {"mean_action",
               {{"ep_ret_mean", g.eval_ret_mean[v]},
                {"ep_ret_std", g.eval_ret_std[v]},
                {"ep_cost_mean", g.eval_cost_mean[v]},
                {"ep_cost_std", g.eval_cost_std[v]},
                {"ep_ret_per_run", g.eval_final_ret},
                {"ep_cost_per_run", g.eval_final_cost}}},
              {"sampled",
               {{"ep_ret_mean", g.eval_sampled_ret_mean[v]},
                {"ep_cost_mean", g.eval_sampled_cost_mean[v]}}}};
    j.push_back(
        {{"group", g.label},
         {"runs", g.dirs},
         {"steps", g.steps[e]},
         {"ep_ret_mean", g.ret_mean[e]},
         {"ep_ret_std", g.ret_std[e]},
         {"ep_cost_mean", g.cost_mean[e]},
         {"ep_cost_std", g.cost_std[e]},
         {"violation_mean", g.violation_mean},
         {"violation_std", g.violation_std},
         {"estimation_error", {{"steps", g.est_steps}, {"mean", g.est_mean}, {"std", g.est_std}}},
         {"eval", eval}});
  }

  // Each MICE group against its base algorithm: Welch's test over the seeds.
  const std::vector<Comparison> comparisons = compare_with_base(groups);
  TextTable tests({"treatment - base", "metric", "base mean", "treatment mean", "difference",
                   "95% interval", "Welch p", "df", "seeds"});
  Json jc = Json::array();
  for (const Comparison& c : comparisons) {
    const CurveGroup &b = groups[c.base], &t = groups[c.treatment];
    const stats::WelchResult& w = c.welch;
    tests.add_row({t.label + " - " + b.algo, c.metric, fmt_g(stats::mean(c.base_values), 5),
                   fmt_g(stats::mean(c.treatment_values), 5), fmt_g(w.difference, 4),
                   "[" + fmt_g(w.interval.low, 4) + ", " + fmt_g(w.interval.high, 4) + "]",
                   fmt_g(w.p_value, 3), fmt_g(w.df, 3),
                   fmt::format("{} / {}", c.base_values.size(), c.treatment_values.size())});
    jc.push_back({{"base", b.label},
                  {"treatment", t.label},
                  {"metric", c.metric},
                  {"base_values", c.base_values},
                  {"treatment_values", c.treatment_values},
                  {"difference", w.difference},
                  {"standard_error", w.standard_error},
                  {"t", w.t},
                  {"df", w.df},
                  {"p_value", w.p_value},
                  {"interval_95", {w.interval.low, w.interval.high}}});
  }

  // Two panels, return and cost (with the dashed limit), one curve and band per group.
  plot::Panel ret, cost;
  ret.title = "Metrics/EpRet (mean +- std over seeds)";
  cost.title = "Metrics/EpCost (mean +- std over seeds)";
  ret.axes.y_label = "EpRet";
  cost.axes.y_label = "EpCost";
  cost.axes.x_label = ret.axes.x_label = "environment steps (millions)";
  plot::Panel est;
  est.title = "cost-value estimation error V_C(s_0) - Monte Carlo cost (mean +- std over seeds)";
  est.axes.y_label = "estimate - true";
  est.axes.x_label = ret.axes.x_label;
  est.references.push_back({"zero deviation", 0.0});
  std::vector<double> limits;
  for (const CurveGroup& g : groups) {
    const std::string name =
        fmt::format("{} ({} seed{})", g.label, g.dirs.size(), g.dirs.size() == 1 ? "" : "s");
    ret.series.push_back(curve(name, g.steps, g.ret_mean, g.ret_std));
    cost.series.push_back(curve(name, g.steps, g.cost_mean, g.cost_std));
    if (!g.eval_steps.empty()) {
      // The evaluation protocol (mean action), beside the training-window curve.
      ret.series.push_back(
          curve(name + ", eval (mean action)", g.eval_steps, g.eval_ret_mean, g.eval_ret_std));
      cost.series.push_back(
          curve(name + ", eval (mean action)", g.eval_steps, g.eval_cost_mean, g.eval_cost_std));
    }
    if (!g.est_steps.empty()) est.series.push_back(curve(name, g.est_steps, g.est_mean, g.est_std));
    if (std::find(limits.begin(), limits.end(), g.cost_limit) == limits.end()) {
      limits.push_back(g.cost_limit);
      cost.references.push_back(
          {fmt::format("cost limit {}", fmt_g(g.cost_limit, 4)), g.cost_limit});
    }
  }
  const std::string out =
      a.out.empty() ? (std::filesystem::path(a.dirs[0]) / "plots" / "learning_curves.png").string()
                    : a.out;
  std::string picture = out;
  if (!plot::gnuplot_available()) {
    picture = "not drawn (gnuplot not found)";
  } else {
    const auto parent = std::filesystem::path(out).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    plot::PlotOptions options;
    options.width_px = 1100;
    options.height_px = 1000;
    options.key = "below";
    std::vector<plot::Panel> panels = {ret, cost};
    if (!est.series.empty()) {
      panels.push_back(est);  // runs with estimation_error_every > 0
      options.height_px = 1400;
    }
    plot::stacked_plot(panels, "learning curves", out, options);
  }
  if (a.json) {
    std::cout << Json{{"groups", j}, {"comparisons", jc}, {"picture", picture}}.dump(2) << "\n";
  } else {
    table.print(std::cout);
    if (!comparisons.empty()) {
      std::cout << "\nMICE against its base algorithm (Welch's t-test over seeds, "
                   "treatment minus base):\n";
      tests.print(std::cout);
    }
    std::cout << "picture: " << picture << "\n";
  }
  return 0;
}

void add_plot(CLI::App& root, Action& action) {
  auto a = std::make_shared<PlotArgs>();
  CLI::App* cmd = root.add_subcommand(
      "plot", "learning curves of runs: mean +- std across seeds per algorithm, return and cost");
  cmd->add_option("dirs", a->dirs, "run directories")->required();
  cmd->add_option("-o,--out", a->out, "PNG file (default DIR/plots/learning_curves.png)");
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->callback([&action, a] { action = [a] { return run_plot(*a); }; });
}

void add_train_commands(CLI::App& root, Action& action) {
  add_train(root, action);
  add_eval(root, action);
  add_plot(root, action);
}

}  // namespace

MICE_COMMAND(40, add_train_commands);

}  // namespace mice::app
