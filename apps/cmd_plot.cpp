// `mice cmdp plot-grid`: pictures of a policy on a gridworld model (V_C, c^E, actions).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "finite_cmdp/constrained.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/io.hpp"
#include "lib/error.hpp"
#include "lib/plot/plot.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// Where each state sits on the grid: cell (x[s], y[s]) of a width x height grid.
struct GridLayout {
  Index width = 0, height = 0;
  std::vector<Index> x, y;
};

// Reads the layout from the state names "(x,y)" and checks it against the (x, y)
// features scaled to [0, 1] and the four moves; throws InputError for any other model.
GridLayout grid_layout(const Cmdp& m, const std::string& where) {
  const std::string not_grid = "not a gridworld model (plot-grid needs ";
  if (m.num_actions != 4) throw InputError(where, not_grid + "4 actions: up, right, down, left)");
  if (Index(m.state_names.size()) != m.num_states || m.features.rows() != m.num_states ||
      m.features.cols() != 2)
    throw InputError(where, not_grid + "state names \"(x,y)\" and 2 features per state)");

  // Cells from the names.
  GridLayout g;
  g.x.resize(m.num_states);
  g.y.resize(m.num_states);
  for (Index s = 0; s < m.num_states; ++s) {
    long x = -1, y = -1;
    char extra = 0;
    if (std::sscanf(m.state_names[s].c_str(), "(%ld,%ld)%c", &x, &y, &extra) != 2 || x < 0 || y < 0)
      throw InputError(where, not_grid + "state names \"(x,y)\", state " + std::to_string(s) +
                                  " is named '" + m.state_names[s] + "')");
    g.x[s] = x;
    g.y[s] = y;
    g.width = std::max<Index>(g.width, x + 1);
    g.height = std::max<Index>(g.height, y + 1);
  }

  // Every cell exactly once, and features equal to the scaled coordinates.
  if (g.width * g.height != m.num_states)
    throw InputError(where, not_grid + "one state per cell of a full rectangle)");
  std::vector<bool> seen(m.num_states, false);
  for (Index s = 0; s < m.num_states; ++s) {
    const Index cell = g.y[s] * g.width + g.x[s];
    if (seen[cell])
      throw InputError(where, not_grid + "distinct cells, " + m.state_names[s] + " appears twice)");
    seen[cell] = true;
    const double fx = g.width > 1 ? double(g.x[s]) / double(g.width - 1) : 0.0;
    const double fy = g.height > 1 ? double(g.y[s]) / double(g.height - 1) : 0.0;
    if (std::abs(m.features(s, 0) - fx) > 1e-9 || std::abs(m.features(s, 1) - fy) > 1e-9)
      throw InputError(where, not_grid + "features (x, y) scaled to [0, 1] matching the names)");
  }
  return g;
}

// A per-state vector laid out as the H x W grid heatmap() draws.
RowMat on_grid(const GridLayout& g, const Vec& v) {
  RowMat out(g.height, g.width);
  for (Index s = 0; s < v.size(); ++s) out(g.y[s], g.x[s]) = v[s];
  return out;
}

// The most likely action of each state as an arrow (a "+" where actions tie).
std::vector<std::string> action_arrows(const GridLayout& g, const Policy& pi) {
  static const char* const arrows[4] = {"\u2191", "\u2192", "\u2193", "\u2190"};
  std::vector<std::string> labels(g.width * g.height);
  for (Index s = 0; s < pi.rows(); ++s) {
    Index best = 0;
    pi.row(s).maxCoeff(&best);
    int ties = 0;
    for (Index a = 0; a < pi.cols(); ++a) ties += pi(s, a) >= pi(s, best) - 1e-12;
    labels[g.y[s] * g.width + g.x[s]] = ties > 1 ? "+" : arrows[best];
  }
  return labels;
}

void add_plot_grid(CLI::App& cmdp, Action& action) {
  auto* cmd = cmdp.add_subcommand(
      "plot-grid", "draw V_C of a policy, the cost c^E(s) and the greedy actions of a gridworld");
  struct PlotArgs {
    std::string file, policy = "uniform", out;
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
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      const Cmdp m = load_model(a->file);
      const GridLayout g = grid_layout(m, a->file);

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
      const Evaluation e = evaluate(m, pi);

      // Three pictures: V_C, c^E(s) (averaged over actions), actions over V_R.
      std::error_code ec;
      std::filesystem::create_directories(a->out, ec);
      if (ec) throw InputError(a->out, "cannot create the folder: " + ec.message());
      const std::filesystem::path dir(a->out);
      const std::string v_cost = (dir / "value_cost.png").string();
      const std::string cost = (dir / "cost.png").string();
      const std::string actions = (dir / "actions.png").string();
      const std::string tag = " (" + m.name + ", policy " + a->policy + ")";
      plot::heatmap(on_grid(g, e.V_C), "V_C" + tag, v_cost);
      plot::heatmap(on_grid(g, m.C.rowwise().mean()), "extrinsic cost c^E(s)" + tag, cost);
      plot::heatmap(on_grid(g, e.V_R), "greedy action over V_R" + tag, actions,
                    action_arrows(g, pi));

      Report r;
      r.add("model", m.name)
          .add("width", g.width)
          .add("height", g.height)
          .add("policy", a->policy)
          .add("J_R", e.J_R)
          .add("J_C", e.J_C)
          .add("value_cost_png", v_cost)
          .add("cost_png", cost)
          .add("actions_png", actions);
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
