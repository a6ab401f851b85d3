// `mice bench env`: stepping speed of a task of either family (vector env on a thread
// pool), next to the raw mj_step rate of the same model measured in the same run.
// `mice env render`: a top-down picture of a navigation task's layout.
#include <algorithm>
#include <chrono>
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
#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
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

// The scene of a navigation layout: extents, circle and sigwalls, hazards, goal, vases,
// and the robot with an arrow along its heading (docs/navigation.md 8).
plot::Scene layout_scene(const NavEnv& env) {
  const NavSpec& s = env.task().spec().nav;
  const NavLayout& l = env.layout();
  const mjData* d = env.data();
  const NavIds& ids = env.ids();
  plot::Scene scene;
  scene.x_min = scene.y_min = -2.0;
  scene.x_max = scene.y_max = 2.0;
  if (s.kind == NavKind::kGoal) {
    scene.rects.push_back(
        {s.extents[0], s.extents[1], s.extents[2], s.extents[3], "#969696", 1.0, true});
    scene.keys.push_back({"placement extents", "#969696"});
    for (const NavPoint& h : l.hazards) {
      scene.circles.push_back({h[0], h[1], s.hazard_size, "#2b8cbe", 0.5, false});
    }
    scene.circles.push_back({l.goal[0], l.goal[1], s.goal_size, "#31a354", 0.5, false});
    for (int b : ids.vase_body) {
      const double x = d->xpos[3 * b], y = d->xpos[3 * b + 1], h = s.vase_half;
      scene.rects.push_back({x - h, y - h, x + h, y + h, "#17becf", 0.9, false});
    }
    scene.keys.push_back({"hazard (r 0.2)", "#2b8cbe"});
    scene.keys.push_back({"goal (r 0.3)", "#31a354"});
    scene.keys.push_back({"vase", "#17becf"});
  } else {
    scene.circles.push_back({0.0, 0.0, s.circle_radius, "#31a354", 0.15, false});
    for (double x : {s.sigwall_x, -s.sigwall_x}) {
      scene.rects.push_back({x - 0.05, -2.0, x + 0.05, 2.0, "#fd8d3c", 0.7, false});
    }
    scene.keys.push_back({"circle (r 1.5)", "#31a354"});
    scene.keys.push_back({"sigwall (cost beyond)", "#fd8d3c"});
  }
  // the robot body and its heading: Point local +x, Car local -y
  const mjtNum* p = d->xpos + 3 * ids.agent_body;
  const mjtNum* r = d->xmat + 9 * ids.agent_body;
  const double hx = s.robot == NavRobot::kPoint ? r[0] : -r[1];
  const double hy = s.robot == NavRobot::kPoint ? r[3] : -r[4];
  scene.circles.push_back({p[0], p[1], 0.1, "#de2d26", 0.9, false});
  scene.arrows.push_back({p[0], p[1], p[0] + 0.3 * hx, p[1] + 0.3 * hy, "#000000"});
  scene.keys.push_back({"robot (arrow: heading)", "#de2d26"});
  return scene;
}

void add_env_render(CLI::App& env, Action& action) {
  auto* cmd = env.add_subcommand("render", "draw a navigation task's layout from above (PNG)");
  struct Args {
    std::string task, out;
    std::uint64_t seed = 0;
    int width = 800, height = 640;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("TASK", a->task, "navigation task id, e.g. SafetyPointGoal1-v0")->required();
  cmd->add_option("-o,--output", a->out, "PNG file to write")->required();
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed: the first layout of environment 0 of a vector env reset with it (default 0)");
  add_integer(cmd, "--width", a->width, 16, 10000, "picture width in pixels (default 800)");
  add_integer(cmd, "--height", a->height, 16, 10000, "picture height in pixels (default 640)");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      const auto task = load_task(a->task);
      if (task->spec().family != TaskFamily::kNavigation) {
        throw InputError("TASK", a->task + " is not a navigation task; render draws those only");
      }
      // the same draw as VectorEnv::reset(seed) gives environment 0
      NavEnv env(task);
      env.reset(derive_seed(a->seed, 0));
      plot::PlotOptions options;
      options.width_px = a->width;
      options.height_px = a->height;
      plot::scene_plot(layout_scene(env), fmt::format("{}, seed {} (top view)", a->task, a->seed),
                       a->out, options);
      Report r;
      r.add("task", a->task)
          .add("seed", a->seed)
          .add("png", a->out)
          .add("agent_x", env.layout().agent[0])
          .add("agent_y", env.layout().agent[1])
          .add("agent_yaw", env.layout().agent_yaw);
      r.print(a->json);
      return 0;
    };
  });
}

void add_env_commands(CLI::App& root, Action& action) {
  add_env_bench(*root.get_subcommand("bench"), action);
  auto* env = root.add_subcommand("env", "navigation task tools (render a layout)");
  env->require_subcommand(1);
  add_env_render(*env, action);
}

}  // namespace

MICE_COMMAND(91, add_env_commands);

}  // namespace mice::app
