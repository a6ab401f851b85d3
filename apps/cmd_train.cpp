// `mice train` and `mice eval`: on-policy training runs of CPO, PIDLag and their MICE
// variants on the velocity and navigation tasks (run directories, progress.csv,
// checkpoints, resume) and evaluation of a saved policy.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/train/evaluate.hpp"
#include "deep/train/preset.hpp"
#include "deep/train/run.hpp"
#include "deep/train/world_comm.hpp"
#include "lib/error.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;

// The largest step count accepted anywhere (2^53: exact in a double, far beyond any run).
constexpr std::int64_t kMaxSteps = std::int64_t{1} << 53;

struct TrainArgs {
  std::string algo, env, out, config_file, resume, preset;
  std::optional<std::int64_t> steps;
  std::optional<std::uint64_t> seed;
  std::int64_t stop_after = 0;
  std::vector<std::string> assignments;
  bool list_keys = false, list_presets = false, json = false;
};

// The options that change what a rank does, one "--name value" per line, so that the ranks
// of one mpirun can check they were started alike before their first collective.
std::vector<std::string> options_lines(const TrainArgs& a) {
  std::vector<std::string> lines = {
      "--algo " + a.algo,
      "--env " + a.env,
      "--out " + a.out,
      "--config " + a.config_file,
      "--resume " + a.resume,
      "--preset " + a.preset,
      "--steps " + (a.steps ? std::to_string(*a.steps) : std::string("(default)")),
      "--seed " + (a.seed ? std::to_string(*a.seed) : std::string("(default)")),
      "--stop-after " + std::to_string(a.stop_after)};
  for (const std::string& kv : a.assignments) lines.push_back("key " + kv);
  return lines;
}

// Refuses (exit 2 on every rank) ranks started with other options than rank 0: otherwise
// they would wait in different collectives (a rank that stops early leaves the others
// spinning; --resume on one rank and a fresh run on another truncate a broadcast).
void require_same_options(Comm& comm, const TrainArgs& a) {
  if (comm.size() == 1) return;
  const std::vector<std::string> mine = options_lines(a);
  std::string text;
  for (const std::string& line : mine) text += line + "\n";
  const std::vector<std::string> all = comm.allgather(text);
  for (std::size_t r = 1; r < all.size(); ++r) {
    if (all[r] == all[0]) continue;
    // The first line that differs, for the message.
    std::istringstream first(all[0]), other(all[r]);
    std::string x, y;
    while (std::getline(first, x) && std::getline(other, y) && x == y) {
    }
    throw InputError("mpirun", fmt::format("rank {} was started with other options than rank 0 "
                                           "({} against {}); start every rank alike",
                                           r, y.empty() ? "(missing)" : y, x));
  }
}

// The configuration: algorithm defaults, then the preset, then the config file, then the
// flags, then key=value in the order given.
TrainConfig resolve(const TrainArgs& a) {
  if (a.algo.empty()) throw InputError("--algo", "required (known: " + algorithm_list() + ")");
  TrainConfig c = TrainConfig::for_algorithm(a.algo);
  if (!a.preset.empty()) apply_preset(c, find_preset(a.preset));
  if (!a.config_file.empty()) apply_json(c, read_json_file(a.config_file), a.config_file);
  if (!a.env.empty()) set_key(c, "env", a.env, "--env");
  if (a.steps) c.total_steps = *a.steps;
  if (a.seed) c.seed = *a.seed;
  apply_assignments(c, a.assignments);
  validate(c);
  return c;
}

int run_train(const TrainArgs& a) {
  if (a.list_presets) {
    for (const Preset& p : presets()) std::cout << p.name << "  " << p.about << "\n";
    return 0;
  }
  if (a.list_keys) {
    const TrainConfig c = TrainConfig::for_algorithm(a.algo.empty() ? "cpo" : a.algo);
    std::cout << "keys of " << c.algo << " (name, type, default, meaning):\n"
              << describe_keys(c.algo);
    if (!a.preset.empty()) std::cout << describe_preset(find_preset(a.preset), c.algo);
    return 0;
  }
  RunOptions options;
  options.stop_after = a.stop_after;
  // Under mpirun every rank trains its share; rank 0 writes and reports.
  Comm& comm = world_comm();
  require_same_options(comm, a);
  const bool quiet = comm.rank() != 0;
  RunSummary s;
  if (!a.resume.empty()) {
    if (!a.algo.empty() || !a.env.empty() || !a.config_file.empty() || !a.assignments.empty() ||
        a.steps || a.seed || !a.out.empty() || !a.preset.empty())
      throw InputError("--resume", "takes the run's own configuration; drop the other options");
    if (!quiet) std::cerr << "mice train: resuming " << a.resume << "\n";
    s = resume_run(a.resume, options, comm);
  } else {
    const TrainConfig c = resolve(a);
    const std::string dir = a.out.empty() ? default_run_dir(c) : a.out;
    if (!quiet)
      std::cerr << "mice train: " << c.algo << " on " << c.env
                << (c.preset.empty() ? "" : " (preset " + c.preset + ")") << ", " << c.total_steps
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
      "train",
      "train CPO, PIDLag, MICE-CPO or MICE-PIDLag on a velocity or navigation task (run "
      "directory, progress.csv, eval files, checkpoints)");
  cmd->add_option("--algo", a->algo, algorithm_list());
  // An empty --env or --out is refused, not read as "not given" (the default).
  const CLI::Validator nonempty(
      [](std::string& v) { return v.empty() ? std::string("must not be empty") : std::string(); },
      "TEXT");
  cmd->add_option("--env", a->env, "task id (default SafetyHopperVelocity-v1)")->check(nonempty);
  add_integer(cmd, "--steps", a->steps, std::int64_t{1}, kMaxSteps,
              "total environment steps (default 1e7)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0}, "run seed (default 0)");
  cmd->add_option("--out", a->out, "run directory (default runs/<date>_<algo>_<env>_s<seed>)")
      ->check(nonempty);
  cmd->add_option("--preset", a->preset,
                  "start from a named configuration (--list-presets); later keys override it");
  cmd->add_option("--config", a->config_file, "JSON file of key: value (or a run's config.json)");
  cmd->add_option("--resume", a->resume, "continue the run in this directory");
  add_integer(cmd, "--stop-after", a->stop_after, std::int64_t{0}, kMaxSteps,
              "stop after this many epochs (resume later)");
  cmd->add_flag("--list-keys", a->list_keys,
                "print the keys of --algo with defaults (and what --preset sets) and exit");
  cmd->add_flag("--list-presets", a->list_presets, "print the presets and exit");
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

}  // namespace

void add_train_commands(CLI::App& root, Action& action) {
  add_train(root, action);
  add_eval(root, action);
}

}  // namespace mice::app
