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

}  // namespace

void add_env_commands(CLI::App& root, Action& action) {
  auto* env = root.add_subcommand("env", "navigation task tools (render a layout)");
  env->require_subcommand(1);
  add_env_render(*env, action);
}

}  // namespace mice::app
