// `mice cmdp lemma2 | converge | underestimation | qlearn | train` and `mice bench qlearn`:
// tabular extrinsic-intrinsic Q-learning (eq. 6), the experiments of lemma 2, theorem 3
// and section 4.1, and the tabular safe policy optimizers (CPO, PIDLag, MICE variants).
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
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

// Tolerance of the lemma-2 identity relative to the scale of Q (issue 3: 1e-12).
constexpr double kLemma2Tolerance = 1e-12;

// CPU time of the calling thread (the benchmark's rate per core on a shared machine).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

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

// --h and --gamma-I: the intrinsic decay of eq. 3 shared by the tabular commands;
// `gamma_range` is the interval the command accepts.
void add_decay_flags(CLI::App* cmd, cost::IntrinsicDecay& d, const std::string& gamma_range) {
  cmd->add_option("--h", d.h, "intrinsic factor h (c^I = h gamma_I^k g)")->capture_default_str();
  cmd->add_option("--gamma-I", d.gamma_I, "intrinsic discount in " + gamma_range)
      ->capture_default_str();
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
  add_integer(cmd, "--updates", a->p.updates, Index{1}, Index{1'000'000'000'000},
              "updates of the whole table (default " + std::to_string(a->p.updates) + ")");
  cmd->add_option("--alpha", a->p.alpha, "constant step size")->capture_default_str();
  add_integer(cmd, "--records", a->p.max_records, Index{0}, Index{1'000'000'000},
              "recorded updates per pair (default " + std::to_string(a->p.max_records) + ")");
  add_decay_flags(cmd, a->p, "(0, 1]");
  add_integer(cmd, "--seed", a->p.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of the learner and of g (default " + std::to_string(a->p.seed) + ")");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      QLearningParams check;  // the learner validates h, gamma_I and alpha the same way
      check.h = a->p.h;
      check.gamma_I = a->p.gamma_I;
      check.alpha = a->p.alpha;
      validate(check);
      const Cmdp m = load_model(a->file);
      const Lemma2Result res = check_lemma2(m, a->p);
      const bool proof_holds = res.rel_proof_form <= kLemma2Tolerance;
      const bool expected_holds = res.rel_printed_expected <= kLemma2Tolerance;
      Report r;
      r.add("model", m.name)
          .add("pairs", res.pairs)
          .add("identities_per_form", res.identities)
          .add("scale", res.scale)
          .add("tolerance_relative", kLemma2Tolerance)
          .add("max_abs_error", res.error_proof_form)
          .add("max_rel_error", res.rel_proof_form)
          .add("proof_form_holds", proof_holds)
          .add("printed_t_sampled_updates_rel_error", res.rel_printed_sampled)
          .add("printed_t_sampled_updates_holds", res.rel_printed_sampled <= kLemma2Tolerance)
          .add("printed_t_expected_updates_rel_error", res.rel_printed_expected)
          .add("printed_t_expected_updates_holds", expected_holds)
          .add("qstar_residual", res.residual)
          .add("note",
               std::string("proof form: t_n from the target actually used; printed t_n uses "
                           "min_a' E_s'[Q_n(s',a')], an identity only when the updates use it"));
      r.print(a->json);
      return proof_holds && expected_holds ? 0 : kExitCheckFailed;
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
  add_integer(cmd, "--updates", a->p.updates, Index{1}, Index{1'000'000'000'000},
              "total updates per run (default " + std::to_string(a->p.updates) + ")");
  cmd->add_option("--power", a->p.power, "step size 1/(1+n(s,a))^p, p in (0.5, 1]")
      ->capture_default_str();
  add_decay_flags(cmd, a->p, "(0, 1)");
  add_enum(cmd, "--clock", a->p.clock, "k of gamma_I^k");
  add_integer(cmd, "--samples", a->p.samples, Index{1}, Index{1'000'000},
              "log-spaced error samples (default " + std::to_string(a->p.samples) + ")");
  cmd->add_option("--tail", a->p.tail_fraction, "fraction of samples used for the rate fit")
      ->capture_default_str();
  add_integer(cmd, "--seed", a->p.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of the learners and of g (default " + std::to_string(a->p.seed) + ")");
  cmd->add_option("--plot", a->plot, "PNG of the error curves on log-log axes");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      ConvergeParams p = a->p;
      if (!(p.h >= 0.0)) throw InputError("--h", "must be >= 0");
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
  add_integer(cmd, "--seeds", a->p.seeds, Index{1}, Index{1'000'000},
              "independent seeds (default " + std::to_string(a->p.seeds) + ")");
  add_integer(cmd, "--updates", a->p.updates, Index{1}, Index{1'000'000'000'000},
              "updates per seed and learner (default " + std::to_string(a->p.updates) + ")");
  cmd->add_option("--alpha", a->p.alpha, "constant step size")->capture_default_str();
  cmd->add_option("--noise", a->p.noise_std, "std of the zero-mean noise on each Q(s',a')")
      ->capture_default_str();
  add_decay_flags(cmd, a->p, "(0, 1]");
  add_enum(cmd, "--clock", a->p.clock, "k of gamma_I^k");
  add_integer(cmd, "--snapshots", a->p.snapshots, Index{1}, Index{1'000'000},
              "error snapshots during a run (default " + std::to_string(a->p.snapshots) + ")");
  cmd->add_option("--confidence", a->p.confidence, "level of the Student-t intervals")
      ->capture_default_str();
  add_integer(cmd, "--seed", a->p.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "base seed (default " + std::to_string(a->p.seed) + ")");
  cmd->add_option("--plot", a->plot, "PNG of the mean signed errors with their intervals");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      require_gnuplot_for(a->plot);
      UnderestimationParams p = a->p;
      QLearningParams check;
      check.h = p.h;
      check.gamma_I = p.gamma_I;
      check.alpha = p.alpha;
      check.noise_std = p.noise_std;
      validate(check);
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
  add_enum(cmd, "--schedule", a->p.schedule, "step-size schedule");
  cmd->add_option("--alpha", a->p.alpha, "constant step size")->capture_default_str();
  cmd->add_option("--power", a->p.power, "p of 1/(1+n)^p")->capture_default_str();
  add_enum(cmd, "--exploration", a->p.exploration, "which pair is updated next");
  cmd->add_option("--epsilon", a->p.epsilon, "epsilon of epsilon_greedy")->capture_default_str();
  add_integer(
      cmd, "--episode-length", a->p.episode_length, Index{1}, Index{1'000'000'000},
      "steps per episode (trajectories) (default " + std::to_string(a->p.episode_length) + ")");
  add_enum(cmd, "--intrinsic", a->p.intrinsic,
           "c^I: none, table (h gamma_I^k g, g ~ U[0,1/2]) or memory (eq. 3)");
  add_decay_flags(cmd, a->p, "(0, 1]");
  add_enum(cmd, "--clock", a->p.clock, "k of gamma_I^k");
  cmd->add_option("--noise", a->p.noise_std,
                  "std of zero-mean noise on each Q(s',a') of the target")
      ->capture_default_str();
  add_integer(cmd, "--seed", a->p.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed (default " + std::to_string(a->p.seed) + ")");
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
  add_integer(cmd, "--iterations", a->p.iterations, Index{1}, Index{100'000'000},
              "policy updates (default " + std::to_string(a->p.iterations) + ")");
  add_integer(cmd, "--seed", a->p.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of the episodes (default " + std::to_string(a->p.seed) + ")");
  auto* threshold =
      cmd->add_option("--threshold", a->threshold, "cost threshold d (default: the model's)");
  add_integer(cmd, "--episodes", a->p.sampling.episodes, Index{1}, Index{100'000'000},
              "episodes per iteration (default " + std::to_string(a->p.sampling.episodes) + ")");
  cmd->add_option("--target-kl", a->p.cpo.target_kl, "CPO trust-region size delta")
      ->capture_default_str();
  add_enum(cmd, "--solver", a->p.cpo.method, "CPO's exact problem-9 solver");
  cmd->add_option("--floor", a->p.cpo.exploration_floor,
                  "CPO exploration floor: act with (1 - floor) pi + floor / A")
      ->capture_default_str();
  cmd->add_option("--pid-kl", a->p.pidlag.target_kl, "KL target of the PIDLag policy step")
      ->capture_default_str();
  cmd->add_option("--kp", a->p.pidlag.pid.kp, "PID proportional gain")->capture_default_str();
  cmd->add_option("--ki", a->p.pidlag.pid.ki, "PID integral gain")->capture_default_str();
  cmd->add_option("--kd", a->p.pidlag.pid.kd, "PID derivative gain")->capture_default_str();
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
      if (p.iterations < 1) throw InputError("--iterations", "must be >= 1");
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

void add_tabular_commands(CLI::App& root, Action& action) {
  auto* cmdp = root.get_subcommand("cmdp");
  add_qlearn(*cmdp, action);
  add_lemma2(*cmdp, action);
  add_converge(*cmdp, action);
  add_underestimation(*cmdp, action);
  add_train(*cmdp, action);
}

void add_qlearn_bench(CLI::App& root, Action& action) {
  auto* bench = root.get_subcommand("bench");
  auto* cmd = bench->add_subcommand(
      "qlearn", "tabular Q-learning updates per second (one thread) on a garnet model");
  struct Args {
    GarnetParams g;
    Index updates = 200000000;
    QLearningParams p = [] {
      QLearningParams q;
      q.schedule = StepSchedule::Constant;  // the benchmark times the cheapest update
      return q;
    }();
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  a->g.states = 10000;
  a->g.threshold = 0.0;  // not used; skips the exact threshold solves
  add_integer(cmd, "--states,-S", a->g.states, Index{1}, cmdp::kMaxPairs,
              "garnet states (default " + std::to_string(a->g.states) + ")");
  add_integer(cmd, "--actions,-A", a->g.actions, Index{1}, cmdp::kMaxPairs,
              "garnet actions (default " + std::to_string(a->g.actions) + ")");
  add_integer(cmd, "--branching,-b", a->g.branching, Index{1}, cmdp::kMaxPairs,
              "garnet next states per pair (default " + std::to_string(a->g.branching) + ")");
  add_integer(cmd, "--updates", a->updates, Index{1}, Index{1'000'000'000'000},
              "timed updates (default " + std::to_string(a->updates) + ")");
  add_enum(cmd, "--schedule", a->p.schedule, "step-size schedule");
  add_integer(cmd, "--seed", a->g.seed, std::uint64_t{0}, ~std::uint64_t{0},
              "garnet seed (default " + std::to_string(a->g.seed) + ")");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->updates < 1) throw InputError("--updates", "must be >= 1");
      const Cmdp m = garnet(a->g);
      QLearner learner(m, a->p);
      learner.run(std::min<Index>(a->updates, 1000000));  // warm caches
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_seconds();
      learner.run(a->updates);
      const double cpu = thread_cpu_seconds() - cpu0;
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Report r;
      r.add("benchmark", std::string("qlearn"))
          .add("states", m.num_states)
          .add("actions", m.num_actions)
          .add("branching", a->g.branching)
          .add("schedule", name_of(a->p.schedule))
          .add("exploration", std::string("pairs"))
          .add("rng", std::string("splitmix64"))
          .add("sampler", std::string("alias tables"))
          .add("threads", 1)
          .add("updates", a->updates)
          .add("seconds", seconds)
          .add("updates_per_second", double(a->updates) / seconds)
          .add("cpu_seconds", cpu)
          .add("updates_per_cpu_second", double(a->updates) / cpu)
          .add("checksum_mean_Q", learner.Q().mean());
      r.print(a->json);
      return 0;
    };
  });
}

}  // namespace

MICE_COMMAND(21, add_tabular_commands);
MICE_COMMAND(92, add_qlearn_bench);

}  // namespace mice::app
