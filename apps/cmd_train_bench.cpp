// `mice bench train`: training throughput of one algorithm on one task against raw
// stepping of the same vector env with the same policy forward pass, in one process.
#include <sys/resource.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/train/config.hpp"
#include "deep/train/trainer.hpp"
#include "deep/train/world_comm.hpp"
#include "lib/error.hpp"
#include "lib/progress.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;

// Peak resident set size of this process in MB (getrusage reports KiB on Linux).
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void add_train_bench(CLI::App& root, Action& action) {
  auto* cmd = root.get_subcommand("bench")->add_subcommand(
      "train",
      "training env-steps/s against raw stepping of the same vector env and policy, with the "
      "rollout/update split and peak RSS");
  struct Args {
    std::string algo = "cpo", env = "SafetyHopperVelocity-v1";
    Index steps = 100000, raw_steps = 0;
    Index threads = 1, envs = 0;
    std::uint64_t seed = 0;
    std::vector<std::string> assignments;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--algo", a->algo, "algorithm (" + algorithm_list() + ")")->capture_default_str();
  cmd->add_option("--env", a->env, "task id")->capture_default_str();
  constexpr Index kMax = Index{1} << 53;
  add_integer(cmd, "--steps", a->steps, Index{1}, kMax,
              "training env steps, whole epochs (default 100000)");
  add_integer(cmd, "--threads", a->threads, Index{1}, Index{1024},
              "threads of the run, the `threads` key (default 1)");
  add_integer(cmd, "--envs", a->envs, Index{1}, Index{1} << 20,
              "environments, the `num_envs` key (default: the algorithm's)");
  add_integer(cmd, "--raw-steps", a->raw_steps, Index{1}, kMax,
              "env steps of the raw baseline, half before and half after training "
              "(default: one epoch's worth)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0}, "run seed (default 0)");
  cmd->add_option("assignments", a->assignments, "key=value overrides as for `mice train`");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      // The configuration as `mice train` resolves it, for a short run.
      TrainConfig c = TrainConfig::for_algorithm(a->algo);
      set_key(c, "env", a->env, "--env");
      c.total_steps = a->steps;
      c.threads = a->threads;
      if (a->envs > 0) c.num_envs = a->envs;
      c.seed = a->seed;
      for (const std::string& s : a->assignments) apply_assignment(c, s);
      if (c.total_steps < c.steps_per_epoch)
        throw InputError("--steps", "must be at least one epoch (steps_per_epoch = " +
                                        std::to_string(c.steps_per_epoch) + ")");
      validate(c);
      const Index raw_steps = a->raw_steps > 0 ? a->raw_steps : c.steps_per_epoch;

      // Raw stepping before and after training (the machine's load may drift), training
      // in between; the epochs' own clocks give the rollout/update split.
      // Under mpirun every rank trains its share (rank 0 reports the whole run).
      Comm& comm = world_comm();
      validate_ranks(c, comm.size());
      Trainer trainer(c, comm);
      double raw_seconds = 0.0;
      Index raw_done = 0;
      auto raw = [&](Index steps) {
        const double rate = trainer.raw_steps_per_second(steps);
        raw_seconds += static_cast<double>(steps) / rate;
        raw_done += steps;
      };
      raw(raw_steps / 2);
      double rollout = 0.0, update = 0.0, epoch_time = 0.0;
      ProgressBar bar("bench " + c.algo + " " + c.env, c.epochs() * c.steps_per_epoch, "steps",
                      false);
      for (std::int64_t e = 0; e < c.epochs(); ++e) {
        LogRow row;
        trainer.run_epoch(row);
        rollout += row.get("Time/Rollout");
        update += row.get("Time/Update");
        epoch_time += row.get("Time/Epoch");
        bar.update((e + 1) * c.steps_per_epoch, "");
      }
      bar.finish();
      raw(raw_steps - raw_steps / 2);

      // Raw stepping ran on every rank at once: their rates add up.
      const double train_steps = static_cast<double>(c.epochs() * c.steps_per_epoch);
      const double train_rate = train_steps / epoch_time;
      const double raw_rate = comm.sum(static_cast<double>(raw_done) / raw_seconds);
      if (comm.rank() != 0) return 0;
      Report r;
      r.add("benchmark", std::string("train"))
          .add("algo", c.algo)
          .add("task", c.env)
          .add("ranks", comm.size())
          .add("threads", c.threads)
          .add("envs", c.num_envs)
          .add("epochs", c.epochs())
          .add("train_env_steps", static_cast<Index>(train_steps))
          .add("train_seconds", epoch_time)
          .add("train_env_steps_per_s", train_rate)
          .add("raw_env_steps", raw_done)
          .add("raw_env_steps_per_s", raw_rate)
          .add("ratio", train_rate / raw_rate)
          .add("rollout_seconds", rollout)
          .add("update_seconds", update)
          .add("rollout_share", rollout / epoch_time)
          .add("update_share", update / epoch_time)
          .add("seconds_per_1e7_steps", 1e7 / train_rate)
          .add("peak_rss_mb", peak_rss_mb())
          .add("hardware_threads", static_cast<int>(std::thread::hardware_concurrency()));
      r.print(a->json);
      return 0;
    };
  });
}

}  // namespace

MICE_COMMAND(94, add_train_bench);

}  // namespace mice::app
