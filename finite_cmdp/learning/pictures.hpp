// Pictures of the tabular experiments (gnuplot PNG through lib/plot): gridworld heatmaps,
// the theorem-3 convergence curves, the section-4.1 underestimation bars and the
// violation curves of the safe policy optimizers.
#pragma once

#include <string>
#include <vector>

#include "finite_cmdp/learning/experiments.hpp"
#include "finite_cmdp/learning/safe_training.hpp"
#include "lib/plot/plot.hpp"

namespace mice::cmdp {

/// Where each state of a gridworld model sits: cell (x[s], y[s]) of a width x height grid.
struct GridLayout {
  Index width = 0, height = 0;
  std::vector<Index> x, y;
};

/// Reads the layout from the state names "(x,y)" and checks it against the (x, y)
/// features scaled to [0, 1] and the four moves; throws InputError (naming `where`) for
/// any other model.
GridLayout grid_layout(const Cmdp& m, const std::string& where);

/// A per-state vector laid out as the H x W grid plot::heatmap draws.
RowMat on_grid(const GridLayout& g, const Vec& v);

/// The most likely action of each state as an arrow ("+" where actions tie), in
/// plot::heatmap's label order.
std::vector<std::string> action_arrows(const GridLayout& g, const Policy& pi);

/// The teaching marks of a gridworld picture: hazard cells (c^E(s, a) > 0 for some a),
/// start cells (rho(s) > 0) and goal cells (absorbing: every action stays), in
/// plot::heatmap's cell order.
plot::GridMarks grid_marks(const Cmdp& m, const GridLayout& g);

/// Settings of the c^I picture.
struct IntrinsicMapParams {
  /// Episodes sampled from the policy; the unsafe ones fill the memory. Default 200.
  Index episodes = 200;
  /// The k of gamma_I^k. Default 0 (no decay yet).
  double k = 0.0;
  /// Seed of the episodes. Default 0.
  std::uint64_t seed = 0;
  /// The cost model (paper variant, eq. 3 exact). Defaults: docs/cost_model.md 2.
  cost::CostModelParams cost;
};

/// Mean c^I of the visits of each state (0 where never visited): `episodes` episodes of
/// `pi` fill a flashbulb memory (threshold d of the model), then c^I of every step is
/// eq. 3 against it. Also returns the number of stored episodes in `stored`.
Vec intrinsic_by_state(const Cmdp& m, const Policy& pi, const IntrinsicMapParams& p,
                       Index* stored = nullptr);

/// The four gridworld pictures of one policy and where they went.
struct GridPictures {
  std::string value_cost, cost, intrinsic, actions;  ///< PNG paths
  Index memory_size = 0;                             ///< unsafe episodes behind the c^I picture
};

/// Draws into folder `dir` (which must exist), with plots/heatmap.gp and the marks of
/// grid_marks: value_cost.png (V_C of pi), cost.png (c^E(s), the mean over actions),
/// intrinsic.png (intrinsic_by_state) and actions.png (the most likely actions over V_R),
/// each with its data (.csv). `tag` ends every title. Throws InputError for a
/// model that is not a gridworld (nothing drawn) or when gnuplot fails.
GridPictures draw_grid_pictures(const Cmdp& m, const Policy& pi, const std::string& dir,
                                const std::string& tag, const IntrinsicMapParams& intrinsic);

/// ||Q_t - Q*_C||_inf against t on log-log axes: the decaying run, and the control
/// (gamma_I = 1) against Q*_C and against Q*_EI. The point t = 0 is left out.
void plot_convergence(const ConvergeResult& r, const std::string& title, const std::string& path,
                      const plot::PlotOptions& options = {});

/// Bars of the mean signed error Q - Q*_C with Student-t intervals: plain and
/// extrinsic-intrinsic, at the end of the runs and averaged over the runs.
void plot_underestimation(const UnderestimationResult& r, double confidence,
                          const std::string& title, const std::string& path,
                          const plot::PlotOptions& options = {});

/// Two panels: the exact J_C per iteration of every trace with the dashed threshold, and
/// the cumulative number of violations. Traces must share the threshold.
void plot_training(const std::vector<SafeTrainingTrace>& traces, const std::string& title,
                   const std::string& path, const plot::PlotOptions& options = {});

}  // namespace mice::cmdp
