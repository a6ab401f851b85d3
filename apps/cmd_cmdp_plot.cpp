// `mice cmdp plot-grid`: pictures of a policy on a gridworld model (V_C, c^E, c^I, actions).
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/io.hpp"
#include "finite_cmdp/learning/pictures.hpp"
#include "lib/error.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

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

void add_plot_commands(CLI::App& root, Action& action) {
  add_plot_grid(*root.get_subcommand("cmdp"), action);
}

}  // namespace

MICE_COMMAND(25, add_plot_commands);

}  // namespace mice::app
