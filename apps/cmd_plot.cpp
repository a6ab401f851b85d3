// `mice plot`: learning curves of training runs across seeds (return, cost, estimation
// error, evaluations; plots/curves.gp, the data beside the PNG as .csv), the summary of
// each group and the Welch comparisons of each MICE group with its base algorithm.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/train/curves.hpp"
#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "lib/stats/stats.hpp"
#include "lib/table.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;

struct PlotArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool json = false, by_step = false;
  std::int64_t epoch = 0;  // --by-step: the epoch's row (0: the last)
};

// `mice plot --by-step`: c^I by step within the episode (intrinsic_by_step.csv, bins of 50
// steps) of one epoch of each MICE run, one curve per run.
int run_by_step(const PlotArgs& a) {
  std::vector<plot::Series> series;
  Json j = Json::array();
  for (const std::string& dir : a.dirs) {
    const std::string path = (std::filesystem::path(dir) / "intrinsic_by_step.csv").string();
    const ProgressTable t = read_progress(path);
    if (t.rows.empty()) throw InputError(path, "has no epoch rows (no epoch finished yet)");
    if (a.epoch > static_cast<std::int64_t>(t.rows.size()))
      throw InputError(
          path, fmt::format("has {} epoch rows, fewer than --epoch {}", t.rows.size(), a.epoch));
    const std::vector<double>& values =
        t.rows[a.epoch > 0 ? static_cast<std::size_t>(a.epoch - 1) : t.rows.size() - 1];
    // The legend: the directory's name, or what follows its seed in a sweep's run name
    // (mice-cpo_SafetyHopperVelocity-v1_s0_mice.variant=paper: "mice.variant=paper").
    plot::Series s;
    s.name = std::filesystem::path(dir).filename().string();
    if (s.name.empty()) s.name = std::filesystem::path(dir).parent_path().filename().string();
    static const std::regex after_seed(".*_s[0-9]+_(.+)");
    std::smatch m;
    if (std::regex_match(s.name, m, after_seed)) s.name = m[1].str();
    Json bins = Json::array();
    for (std::size_t k = 1; k < t.columns.size(); ++k) {
      const std::string& name = t.columns[k];
      if (name.rfind("Step/", 0) != 0)
        throw InputError(path, "column " + name + " is not a Step/N bin");
      const double v = values[k];
      bins.push_back(std::isfinite(v) ? Json(v) : Json(nullptr));
      if (!std::isfinite(v)) continue;
      s.x.push_back(std::stod(name.substr(5)));
      s.y.push_back(v);
    }
    j.push_back({{"run", dir}, {"epoch", values[0]}, {"ci_by_bin", bins}});
    if (!s.x.empty()) series.push_back(std::move(s));
  }
  const std::string out =
      a.out.empty() ? (std::filesystem::path(a.dirs[0]) / "plots" / "ci_by_step.png").string()
                    : a.out;
  std::string picture = "not drawn (gnuplot not found)";
  if (plot::gnuplot_available() && !series.empty()) {
    const auto parent = std::filesystem::path(out).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    plot::LinePlotAxes axes;
    axes.x_label = "step within the episode (start of a 50-step bin)";
    axes.y_label = "mean c^I of the bin";
    // A logarithmic axis when every value is positive: the readings differ by orders.
    axes.log_y = std::all_of(series.begin(), series.end(), [](const plot::Series& s) {
      return std::all_of(s.y.begin(), s.y.end(), [](double v) { return v > 0.0; });
    });
    plot::PlotOptions options;
    options.width_px = 1000;
    options.height_px = 700;
    options.key = "below";
    plot::line_plot(series, axes, "intrinsic cost along the episode", out, options);
    picture = out;
  }
  if (a.json) {
    std::cout << Json{{"runs", j}, {"picture", picture}}.dump(2) << "\n";
  } else {
    for (const Json& r : j)
      std::cout << r.at("run").get<std::string>() << ": epoch " << r.at("epoch").dump()
                << ", first bin " << r.at("ci_by_bin")[0].dump() << "\n";
    std::cout << "picture: " << picture << "\n";
  }
  return 0;
}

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
  // A run given twice (`mice plot A A`, or A and A/) would count as two seeds.
  std::set<std::string> seen;
  for (const std::string& dir : a.dirs) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(dir, ec);
    if (!seen.insert(ec ? dir : canonical.string()).second)
      throw InputError(dir, "is given twice (one run would count as two seeds)");
  }
  if (a.by_step) return run_by_step(a);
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
                   "95% Welch", "Welch p", "df", "95% bootstrap", "perm. p", "MW p", "Holm p",
                   "seeds"});
  Json jc = Json::array();
  std::vector<std::string> unlike;  // comparisons whose groups differ beyond the algorithm
  for (const Comparison& c : comparisons) {
    const CurveGroup &b = groups[c.base], &t = groups[c.treatment];
    const stats::WelchResult& w = c.welch;
    const auto interval = [](double lo, double hi) {
      return "[" + fmt_g(lo, 4) + ", " + fmt_g(hi, 4) + "]";
    };
    tests.add_row({t.label + " - " + b.algo + (c.differs.empty() ? "" : " (NOT LIKE FOR LIKE)"),
                   c.metric, fmt_g(stats::mean(c.base_values), 5),
                   fmt_g(stats::mean(c.treatment_values), 5), fmt_g(w.difference, 4),
                   interval(w.interval.low, w.interval.high), fmt_g(w.p_value, 3), fmt_g(w.df, 3),
                   interval(c.bootstrap.low, c.bootstrap.high), fmt_g(c.permutation_p, 3),
                   fmt_g(c.mann_whitney_p, 3), fmt_g(c.holm_p, 3),
                   fmt::format("{} / {}", c.base_values.size(), c.treatment_values.size())});
    if (!c.differs.empty()) {
      const std::string what = t.label + " against " + b.label + ": " + c.differs;
      if (std::find(unlike.begin(), unlike.end(), what) == unlike.end()) unlike.push_back(what);
    }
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
                  {"interval_95", {w.interval.low, w.interval.high}},
                  {"bootstrap_interval_95", {c.bootstrap.low, c.bootstrap.high}},
                  {"permutation_p", c.permutation_p},
                  {"mann_whitney_p", c.mann_whitney_p},
                  {"holm_p", c.holm_p},
                  {"family_size", c.family},
                  {"like_for_like", c.differs.empty()},
                  {"differs_in", c.differs}});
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
  Json data = nullptr;
  if (!plot::gnuplot_available()) {
    picture = "not drawn (gnuplot not found)";
  } else {
    data = plot::data_file(out);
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
    std::cout << Json{{"groups", j},        {"comparisons", jc}, {"not_like_for_like", unlike},
                      {"picture", picture}, {"data", data},      {"recipe", "plots/curves.gp"}}
                     .dump(2)
              << "\n";
  } else {
    table.print(std::cout);
    if (!comparisons.empty()) {
      std::cout << "\nMICE against its base algorithm over seeds, treatment minus base (Welch's "
                   "t-test, bootstrap, exact permutation and Mann-Whitney tests; Holm over the "
                << comparisons.size() << " comparisons):\n";
      tests.print(std::cout);
      for (const std::string& u : unlike)
        std::cout << "NOT LIKE FOR LIKE: " << u << " (these groups differ in more than the "
                  << "algorithm)\n";
    }
    std::cout << "picture: " << picture;
    if (!data.is_null()) std::cout << " (data " << data.get<std::string>() << ", plots/curves.gp)";
    std::cout << "\n";
  }
  return 0;
}

}  // namespace

void add_plot_command(CLI::App& root, Action& action) {
  auto a = std::make_shared<PlotArgs>();
  CLI::App* cmd = root.add_subcommand(
      "plot",
      "learning curves of runs: mean +- std across seeds per algorithm (return, cost, "
      "evaluations, estimation error) and Welch tests of MICE against its base");
  cmd->add_option("dirs", a->dirs, "run directories")->required();
  cmd->add_option("-o,--out", a->out, "PNG file (default DIR/plots/learning_curves.png)");
  cmd->add_flag("--json", a->json, "print the summary as JSON");
  cmd->add_flag("--by-step", a->by_step,
                "instead: c^I by step within the episode of MICE runs (intrinsic_by_step.csv)");
  add_integer(cmd, "--epoch", a->epoch, std::int64_t{1}, std::int64_t{1} << 40,
              "with --by-step: the epoch to draw (default the last)");
  cmd->callback([&action, a] { action = [a] { return run_plot(*a); }; });
}

}  // namespace mice::app
