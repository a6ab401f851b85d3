// `mice bench env`: stepping speed of a velocity task (vector env on a thread pool),
// next to the raw mj_step rate of the same model measured in the same run.
#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/envs/vector_env.hpp"
#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A fixed table of action batches, uniform in the control range, cycled by both runs.
std::vector<RowMat> action_table(const TaskModel& task, Index num_envs, std::uint64_t seed) {
  const mjModel* m = task.model();
  Rng rng(seed);
  std::vector<RowMat> table(64, RowMat(num_envs, m->nu));
  for (RowMat& batch : table) {
    for (Index i = 0; i < num_envs; ++i) {
      for (int a = 0; a < m->nu; ++a) {
        std::uniform_real_distribution<double> u(m->actuator_ctrlrange[2 * a],
                                                 m->actuator_ctrlrange[2 * a + 1]);
        batch(i, a) = u(rng);
      }
    }
  }
  return table;
}

// Raw MuJoCo on one thread: environment steps of frame_skip mj_step calls with the
// same actions, restarting from qpos0 every `episode` steps (as often as the
// environments reset). Only the mj_step calls are timed.
class RawRunner {
 public:
  RawRunner(const TaskModel& task, Index row, Index episode)
      : m_(task.model()),
        d_(mj_makeData(m_)),
        skip_(task.spec().frame_skip),
        row_(row),
        episode_(episode) {}
  ~RawRunner() { mj_deleteData(d_); }
  RawRunner(const RawRunner&) = delete;
  RawRunner& operator=(const RawRunner&) = delete;

  // Runs `env_steps` more environment steps; returns the seconds spent in mj_step.
  double run(const std::vector<RowMat>& table, Index env_steps) {
    double seconds = 0.0;
    for (Index left = env_steps; left > 0;) {
      if (in_episode_ == 0) {
        mj_resetData(m_, d_);
        mj_forward(m_, d_);
      }
      const Index len = std::min(episode_ - in_episode_, left);
      const auto t0 = Clock::now();
      for (Index k = 0; k < len; ++k, ++done_) {
        const RowMat& batch = table[static_cast<std::size_t>(done_ % 64)];
        for (int a = 0; a < m_->nu; ++a) d_->ctrl[a] = batch(row_, a);
        for (int s = 0; s < skip_; ++s) mj_step(m_, d_);
      }
      seconds += seconds_since(t0);
      left -= len;
      in_episode_ = (in_episode_ + len) % episode_;
    }
    return seconds;
  }

 private:
  const mjModel* m_;
  mjData* d_;
  int skip_;
  Index row_, episode_, in_episode_ = 0, done_ = 0;
};

void add_env_bench(CLI::App& bench, Action& action) {
  auto* cmd =
      bench.add_subcommand("env", "env steps/s of a velocity task, with the raw mj_step rate");
  struct Args {
    std::string task = "SafetyHopperVelocity-v1";
    Index steps = 100000;
    int threads = 1;
    Index envs = 0;
    std::uint64_t seed = 0;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--task", a->task, "task id, e.g. SafetyHopperVelocity-v1")
      ->capture_default_str();
  add_integer(cmd, "--steps", a->steps, Index{1}, Index{1'000'000'000'000},
              "environment steps in total (all envs) (default " + std::to_string(a->steps) + ")");
  add_integer(cmd, "--threads", a->threads, 1, 1024,
              "worker threads (default " + std::to_string(a->threads) + ")");
  add_integer(cmd, "--envs", a->envs, Index{0}, Index{100'000},
              "environments (default: one per thread)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of the resets and the actions (default " + std::to_string(a->seed) + ")");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->steps < 1) throw InputError("--steps", "must be >= 1");
      if (a->threads < 1) throw InputError("--threads", "must be >= 1");
      if (a->envs < 0) throw InputError("--envs", "must be >= 1");
      const Index envs = a->envs == 0 ? a->threads : a->envs;
      const auto task = load_task(a->task);
      const std::vector<RowMat> table = action_table(*task, envs, derive_seed(a->seed, 1));
      const int skip = task->spec().frame_skip;

      // warm up the environments and measure their episode length
      VectorEnv venv(task, envs, a->threads);
      venv.reset(a->seed);
      const int threads = venv.num_threads();
      const Index iterations = std::max<Index>(1, (a->steps + envs - 1) / envs);
      const Index warmup = std::clamp<Index>(iterations / 10, 1, 200);
      Index episodes = 0;
      for (Index k = 0; k < warmup; ++k) {
        venv.step(table[static_cast<std::size_t>(k % 64)]);
        for (Index i = 0; i < envs; ++i) episodes += venv.terminated()[i] || venv.truncated()[i];
      }
      const Index episode = std::max<Index>(1, warmup * envs / std::max<Index>(1, episodes));

      // alternate timed rounds of the environments and of raw mj_step on as many
      // threads, so that a changing machine load affects both alike; the overhead is
      // taken from each side's fastest round (the least disturbed one)
      std::vector<std::unique_ptr<RawRunner>> raw;
      for (int t = 0; t < threads; ++t) {
        raw.push_back(std::make_unique<RawRunner>(*task, t % envs, episode));
      }
      const int rounds = 10;
      double env_seconds = 0.0, best_env = 0.0, best_raw = 0.0;
      std::vector<double> raw_seconds(static_cast<std::size_t>(threads), 0.0);
      std::vector<double> round_seconds(static_cast<std::size_t>(threads), 0.0);
      Index done = 0, raw_per_thread = 0;
      episodes = 0;
      for (int round = 0; round < rounds; ++round) {
        const Index n = iterations * (round + 1) / rounds - iterations * round / rounds;
        if (n == 0) continue;
        const auto t0 = Clock::now();
        for (Index k = 0; k < n; ++k, ++done) {
          venv.step(table[static_cast<std::size_t>(done % 64)]);
          for (Index i = 0; i < envs; ++i) episodes += venv.terminated()[i] || venv.truncated()[i];
        }
        const double sec = seconds_since(t0);
        env_seconds += sec;
        best_env = std::max(best_env, static_cast<double>(n * envs * skip) / sec);
        const Index raw_steps = n * envs / threads;
        std::vector<std::thread> workers;
        for (int t = 0; t < threads; ++t) {
          workers.emplace_back([&, t] { round_seconds[t] = raw[t]->run(table, raw_steps); });
        }
        for (auto& w : workers) w.join();
        double round_rate = 0.0;
        for (int t = 0; t < threads; ++t) {
          raw_seconds[t] += round_seconds[t];
          round_rate += static_cast<double>(raw_steps * skip) / round_seconds[t];
        }
        best_raw = std::max(best_raw, round_rate);
        raw_per_thread += raw_steps;
      }
      const Index env_steps = iterations * envs;
      const double physics = static_cast<double>(env_steps * skip) / env_seconds;
      double raw_rate = 0.0;
      for (double sec : raw_seconds) raw_rate += static_cast<double>(raw_per_thread * skip) / sec;

      Report r;
      r.add("benchmark", std::string("env"))
          .add("task", task->spec().id)
          .add("threads", threads)
          .add("envs", envs)
          .add("frame_skip", skip)
          .add("env_steps", env_steps)
          .add("episodes", episodes)
          .add("mean_episode_length", static_cast<double>(env_steps) / std::max<Index>(1, episodes))
          .add("seconds", env_seconds)
          .add("env_steps_per_s", static_cast<double>(env_steps) / env_seconds)
          .add("physics_steps_per_s", physics)
          .add("raw_mj_steps_per_s", raw_rate)
          .add("overhead_vs_raw_mean", raw_rate / physics - 1.0)
          .add("best_round_physics_steps_per_s", best_env)
          .add("best_round_raw_mj_steps_per_s", best_raw)
          .add("overhead_vs_raw", best_raw / best_env - 1.0)
          .add("mujoco_version", mj_version())
          .add("hardware_threads", static_cast<int>(std::thread::hardware_concurrency()));
      r.print(a->json);
      return 0;
    };
  });
}

void add_env_commands(CLI::App& root, Action& action) {
  add_env_bench(*root.get_subcommand("bench"), action);
}

}  // namespace

MICE_COMMAND(91, add_env_commands);

}  // namespace mice::app
