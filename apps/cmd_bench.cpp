// `mice bench ...`: every speed and memory measurement of the project (docs/benchmarks.md):
// `solve` (exact evaluation of a gridworld policy), `qlearn` (tabular Q-learning updates),
// `env` (stepping a task next to raw mj_step), `mlp` (the policy network's passes) and
// `train` (training throughput of one algorithm against raw stepping, in one process).
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/envs/nav_env.hpp"
#include "deep/envs/vector_env.hpp"
#include "deep/nets/gaussian_policy.hpp"
#include "deep/train/config.hpp"
#include "deep/train/preset.hpp"
#include "deep/train/trainer.hpp"
#include "deep/train/world_comm.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/qlearning.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/progress.hpp"
#include "lib/rng.hpp"

namespace mice::app {

namespace {

// ---- Finite CMDPs: exact solves and tabular updates ---------------------------------
namespace finite {

using namespace mice::cmdp;

// The benchmark gridworld: N x N, a hazard band across the middle, goal bottom-right,
// a step reward of -0.01 so that every right-hand side is dense.
GridworldParams bench_grid(Index n) {
  GridworldParams p;
  p.width = p.height = n;
  p.gamma = 0.99;
  p.step_reward = -0.01;
  p.hazards.clear();
  for (Index x = n / 4; x < (3 * n) / 4; ++x) p.hazards.push_back({x, n / 2, 1.0});
  p.start = {0, 0, 0.0};
  p.goal = {n - 1, 0, 0.0};
  return p;
}

// Writes a sparse matrix in Matrix Market coordinate format (1-based), atomically.
void write_matrix_market(const SpMat& M, const std::string& path) {
  std::string text = fmt::format("%%MatrixMarket matrix coordinate real general\n{} {} {}\n",
                                 M.rows(), M.cols(), M.nonZeros());
  for (Index i = 0; i < M.outerSize(); ++i)
    for (SpMat::InnerIterator it(M, i); it; ++it)
      text += fmt::format("{} {} {:.17g}\n", i + 1, it.col() + 1, it.value());
  write_file_atomic(path, text);
}

// Writes a dense vector in Matrix Market array format, atomically.
void write_matrix_market(const Vec& b, const std::string& path) {
  std::string text = fmt::format("%%MatrixMarket matrix array real general\n{} 1\n", b.size());
  for (Index i = 0; i < b.size(); ++i) text += fmt::format("{:.17g}\n", b[i]);
  write_file_atomic(path, text);
}

void add_cmdp_eval(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "cmdp-eval", "exact evaluation of the uniform policy on an N x N gridworld (gamma 0.99)");
  struct Args {
    Index grid = 100;
    SolverKind solver = SolverKind::Auto;
    std::string export_prefix;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  add_integer(cmd, "--grid", a->grid, Index{2}, Index{5'000},
              "side N of the grid (N*N states) (default " + std::to_string(a->grid) + ")");
  add_enum(cmd, "--solver", a->solver, "linear solver");
  cmd->add_option(
      "--export", a->export_prefix,
      "also write M = I - gamma P_pi and the reward right-hand side as PREFIX_M.mtx and "
      "PREFIX_b.mtx (Matrix Market), to time other solvers on the same system");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->grid < 2) throw InputError("--grid", "must be >= 2");
      SolveOptions options;
      options.solver = a->solver;

      // Build the model, then time the exact evaluation (set-up and all solves).
      const auto t0 = std::chrono::steady_clock::now();
      const Cmdp m = gridworld(bench_grid(a->grid));
      const double build =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto t1 = std::chrono::steady_clock::now();
      const Evaluation e = evaluate(m, uniform_policy(m), options);
      const double total =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();

      if (!a->export_prefix.empty()) {
        const Policy pi = uniform_policy(m);
        SolveOptions no_factorization;
        no_factorization.solver = SolverKind::Krylov;
        const PolicySystem system(m, pi, no_factorization);
        write_matrix_market(system.matrix(), a->export_prefix + "_M.mtx");
        write_matrix_market(policy_average(pi, m.R), a->export_prefix + "_b.mtx");
      }

      Report r;
      r.add("benchmark", std::string("cmdp-eval"))
          .add("grid", a->grid)
          .add("states", m.num_states)
          .add("nonzeros_P", static_cast<Index>(m.P.nonZeros()))
          .add("solver", name_of(e.report.solver))
          .add("fell_back", e.report.fell_back)
          .add("iterations", e.report.iterations)
          .add("residual", e.report.residual)
          .add("solves", 3)
          .add("seconds", total)
          .add("seconds_linear", e.report.seconds)
          .add("seconds_build_model", build)
          .add("threads", Eigen::nbThreads())
          .add("J_R", e.J_R)
          .add("J_C", e.J_C);
      r.print(a->json);
      return 0;
    };
  });
}

// CPU time of the calling thread (the benchmark's rate per core on a shared machine).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void add_qlearn_bench(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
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

}  // namespace finite

// ---- Deep module: environments, networks, training ----------------------------------
namespace deep_benches {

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
        batch(i, a) = uniform(rng, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
      }
    }
  }
  return table;
}

// Raw MuJoCo on one thread: environment steps of frame_skip mj_step calls with the
// same actions, restarting every `episode` steps (as often as the environments reset)
// from qpos0, or for a navigation task from a copy of `start` (a placed layout; qpos0
// of a navigation world puts every object at the origin). Only the mj_step calls are
// timed.
class RawRunner {
 public:
  RawRunner(const TaskModel& task, Index row, Index episode, const mjData* start)
      : m_(task.model()),
        d_(mj_makeData(m_)),
        start_(start != nullptr ? mj_copyData(nullptr, m_, start) : nullptr),
        skip_(task.spec().frame_skip),
        row_(row),
        episode_(episode) {}
  ~RawRunner() {
    mj_deleteData(d_);
    if (start_ != nullptr) mj_deleteData(start_);
  }
  RawRunner(const RawRunner&) = delete;
  RawRunner& operator=(const RawRunner&) = delete;

  // Runs `env_steps` more environment steps; returns the seconds spent in mj_step.
  double run(const std::vector<RowMat>& table, Index env_steps) {
    double seconds = 0.0;
    for (Index left = env_steps; left > 0;) {
      if (in_episode_ == 0) {
        if (start_ != nullptr) {
          mj_copyData(d_, m_, start_);
        } else {
          mj_resetData(m_, d_);
        }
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
  mjData* start_;
  int skip_;
  Index row_, episode_, in_episode_ = 0, done_ = 0;
};

void add_env_bench(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand("env", "env steps/s of a task, with the raw mj_step rate");
  struct Args {
    std::string task = "SafetyHopperVelocity-v1";
    Index steps = 100000;
    int threads = 1;
    Index envs = 0;
    std::uint64_t seed = 0;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--task", a->task, "task id, e.g. SafetyHopperVelocity-v1, SafetyPointGoal1-v0")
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
      const bool nav = task->spec().family == TaskFamily::kNavigation;
      for (int t = 0; t < threads; ++t) {
        const mjData* start = nullptr;
        std::unique_ptr<Env> first;
        if (nav) {
          first = make_env(task);
          std::vector<double> obs(static_cast<std::size_t>(first->obs_dim()));
          first->reset(derive_seed(a->seed, static_cast<std::uint64_t>(t % envs)), obs);
          start = first->data();
        }
        raw.push_back(std::make_unique<RawRunner>(*task, t % envs, episode, start));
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

// Seconds taken by `iters` calls of f, after up to 10 untimed warm-up calls.
template <typename F>
double time_loop(Index iters, F&& f) {
  for (Index i = 0; i < std::min<Index>(iters, 10); ++i) f();
  const auto t0 = std::chrono::steady_clock::now();
  for (Index i = 0; i < iters; ++i) f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void add_mlp_bench(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "mlp",
      "forward/backward samples per second of the 64x64 tanh policy MLP (11 -> 3), one thread");
  struct Args {
    Index batch = 64;
    Index iters = 2000;
    Index obs_dim = 11;
    Index act_dim = 3;
    std::uint64_t seed = 0;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  add_integer(cmd, "--batch", a->batch, Index{1}, Index{1'000'000},
              "samples per call (default " + std::to_string(a->batch) + ")");
  add_integer(cmd, "--iters", a->iters, Index{1}, Index{1'000'000'000},
              "timed calls of each kind (default " + std::to_string(a->iters) + ")");
  add_integer(cmd, "--obs-dim", a->obs_dim, Index{1}, Index{100'000},
              "input features (Hopper: 11) (default " + std::to_string(a->obs_dim) + ")");
  add_integer(cmd, "--act-dim", a->act_dim, Index{1}, Index{100'000},
              "outputs (Hopper: 3) (default " + std::to_string(a->act_dim) + ")");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of weights and inputs (default " + std::to_string(a->seed) + ")");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->batch < 1) throw InputError("--batch", "must be >= 1");
      if (a->iters < 1) throw InputError("--iters", "must be >= 1");
      if (a->obs_dim < 1) throw InputError("--obs-dim", "must be >= 1");
      if (a->act_dim < 1) throw InputError("--act-dim", "must be >= 1");

      // The default policy (64x64 tanh, PyTorch init), random inputs and directions.
      Rng rng(a->seed);
      deep::GaussianPolicy pi(a->obs_dim, a->act_dim);
      pi.init(rng);
      const nn::Mlp& mlp = pi.mlp();
      const Vec theta = pi.params().head(mlp.num_params());
      RowMat x(a->batch, a->obs_dim), dy(a->batch, a->act_dim);
      for (Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
      for (Index i = 0; i < dy.size(); ++i) dy.data()[i] = normal(rng);
      Vec v(pi.num_params()), grad = Vec::Zero(mlp.num_params()), fv(pi.num_params());
      for (Index i = 0; i < v.size(); ++i) v[i] = normal(rng);
      nn::MlpWorkspace ws(mlp, a->batch);
      auto pws = pi.workspace(a->batch);

      // Time each pass; backward reuses one forward (it only reads the activations).
      const double t_fwd = time_loop(a->iters, [&] { mlp.forward(theta, x, ws); });
      mlp.forward(theta, x, ws);
      const double t_bwd = time_loop(a->iters, [&] { mlp.backward(theta, dy, ws, grad); });
      const double t_jvp =
          time_loop(a->iters, [&] { mlp.jvp(theta, v.head(mlp.num_params()), x, ws); });
      const double t_fvp = time_loop(a->iters, [&] { pi.fisher_vector_product(x, v, pws, fv); });

      // Forward flops per sample: 2 * (multiply-adds of every layer).
      double macs = 0.0;
      for (Index l = 0; l < mlp.num_layers(); ++l) {
        macs += static_cast<double>(mlp.fan_in(l) * mlp.fan_out(l));
      }
      const double samples = static_cast<double>(a->batch * a->iters);
      Report r;
      r.add("benchmark", std::string("mlp"))
          .add("network",
               std::to_string(a->obs_dim) + "-64-64-" + std::to_string(a->act_dim) + " tanh")
          .add("params", mlp.num_params())
          .add("batch", a->batch)
          .add("iters", a->iters)
          .add("threads", 1)
          .add("forward_samples_per_s", samples / t_fwd)
          .add("backward_samples_per_s", samples / t_bwd)
          .add("jvp_samples_per_s", samples / t_jvp)
          .add("fvp_samples_per_s", samples / t_fvp)
          .add("forward_gflops", 2.0 * macs * samples / t_fwd * 1e-9)
          .add("seconds_total", t_fwd + t_bwd + t_jvp + t_fvp);
      r.print(a->json);
      return 0;
    };
  });
}

// Peak resident set size of this process in MB (getrusage reports KiB on Linux).
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void add_train_bench(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "train",
      "training env-steps/s against raw stepping of the same vector env and policy, with the "
      "rollout/update split and peak RSS");
  struct Args {
    std::string algo = "cpo", env = "SafetyHopperVelocity-v1", preset;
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
              "env steps of the raw baseline, in equal parts before the first epoch and "
              "after each (default: one epoch's worth)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0}, "run seed (default 0)");
  cmd->add_option("--preset", a->preset, "start from a preset, as `mice train --preset`");
  cmd->add_option("assignments", a->assignments, "key=value overrides as for `mice train`");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      // The configuration as `mice train` resolves it, for a short run.
      TrainConfig c = TrainConfig::for_algorithm(a->algo);
      if (!a->preset.empty()) apply_preset(c, find_preset(a->preset));
      set_key(c, "env", a->env, "--env");
      c.total_steps = a->steps;
      c.threads = a->threads;
      if (a->envs > 0) c.num_envs = a->envs;
      c.seed = a->seed;
      apply_assignments(c, a->assignments);
      if (c.total_steps < c.steps_per_epoch)
        throw InputError("--steps", "must be at least one epoch (steps_per_epoch = " +
                                        std::to_string(c.steps_per_epoch) + ")");
      validate(c);
      const Index raw_steps = a->raw_steps > 0 ? a->raw_steps : c.steps_per_epoch;

      // Raw stepping in equal parts before the first epoch and after each one, so that
      // a drift of the machine's speed during the run reaches both rates alike (an epoch
      // resets its environments, so the raw steps between epochs leave training
      // unchanged); the epochs' own clocks give the rollout/update split.
      // Under mpirun every rank trains its share (rank 0 reports the whole run).
      Comm& comm = world_comm();
      validate_ranks(c, comm.size());
      Trainer trainer(c, comm);
      const std::int64_t epochs = c.epochs();
      const Index raw_part = std::max<Index>(1, raw_steps / (epochs + 1));
      double raw_seconds = 0.0;
      Index raw_done = 0;
      std::vector<double> raw_rates;  // each part's rate on this rank
      auto raw = [&] {
        const double rate = trainer.raw_steps_per_second(raw_part);
        raw_rates.push_back(rate);
        raw_seconds += static_cast<double>(raw_part) / rate;
        raw_done += raw_part;
      };
      raw();
      double rollout = 0.0, update = 0.0, epoch_time = 0.0;
      std::vector<double> epoch_rates;
      ProgressBar bar("bench " + c.algo + " " + c.env, epochs * c.steps_per_epoch, "steps", false);
      for (std::int64_t e = 0; e < epochs; ++e) {
        LogRow row;
        trainer.run_epoch(row);
        rollout += row.get("Time/Rollout");
        update += row.get("Time/Update");
        epoch_time += row.get("Time/Epoch");
        epoch_rates.push_back(static_cast<double>(c.steps_per_epoch) / row.get("Time/Epoch"));
        bar.update((e + 1) * c.steps_per_epoch, "");
        raw();
      }
      bar.finish();

      // Raw stepping ran on every rank at once: their rates add up. Each epoch's ratio
      // sets its rate against the raw parts just before and after it.
      const double train_steps = static_cast<double>(epochs * c.steps_per_epoch);
      const double train_rate = train_steps / epoch_time;
      const double raw_rate = comm.sum(static_cast<double>(raw_done) / raw_seconds);
      double ratio_min = std::numeric_limits<double>::infinity(), ratio_max = 0.0;
      for (std::size_t e = 0; e < epoch_rates.size(); ++e) {
        const double around = comm.sum(0.5 * (raw_rates[e] + raw_rates[e + 1]));
        const double ratio = epoch_rates[e] / around;
        ratio_min = std::min(ratio_min, ratio);
        ratio_max = std::max(ratio_max, ratio);
      }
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
          .add("epoch_ratio_min", ratio_min)
          .add("epoch_ratio_max", ratio_max)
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

}  // namespace deep_benches

}  // namespace

void add_bench_commands(CLI::App& root, Action& action) {
  auto* bench = root.add_subcommand("bench", "benchmarks (results go in docs/benchmarks.md)");
  bench->require_subcommand(1);
  finite::add_cmdp_eval(*bench, action);
  deep_benches::add_env_bench(*bench, action);
  finite::add_qlearn_bench(*bench, action);
  deep_benches::add_mlp_bench(*bench, action);
  deep_benches::add_train_bench(*bench, action);
}

}  // namespace mice::app
