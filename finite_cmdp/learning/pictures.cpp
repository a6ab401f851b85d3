#include "finite_cmdp/learning/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/learning/episode_intrinsic.hpp"
#include "lib/error.hpp"

namespace mice::cmdp {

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

plot::GridMarks grid_marks(const Cmdp& m, const GridLayout& g) {
  plot::GridMarks marks;
  for (Index s = 0; s < m.num_states; ++s) {
    const Index cell = g.y[s] * g.width + g.x[s];
    if (m.C.row(s).maxCoeff() > 0) marks.hazards.push_back(cell);
    if (m.rho[s] > 0) marks.starts.push_back(cell);
    // Absorbing: P(s | s, a) = 1 for every action a.
    bool absorbing = true;
    for (Index a = 0; a < m.num_actions; ++a)
      absorbing = absorbing && m.P.coeff(m.sa(s, a), s) == 1.0;
    if (absorbing) marks.goals.push_back(cell);
  }
  return marks;
}

Vec intrinsic_by_state(const Cmdp& m, const Policy& pi, const IntrinsicMapParams& p,
                       Index* stored) {
  // Episodes of pi fill the memory; then c^I of every step, averaged per state.
  SamplingParams sampling;
  sampling.episodes = p.episodes;
  EpisodeSampler sampler(m, p.seed);
  EpisodeBatch batch;
  sampler.sample(pi, sampling, batch);
  EpisodeIntrinsic mice(m, p.cost);
  std::vector<double> ci;
  mice.process(batch, m.threshold, p.k, ci);
  Vec sum = Vec::Zero(m.num_states), visits = Vec::Zero(m.num_states);
  for (Index t = 0; t < batch.steps(); ++t) {
    sum[batch.state[t]] += ci[t];
    visits[batch.state[t]] += 1.0;
  }
  if (stored) *stored = mice.memory().size();
  return (visits.array() > 0).select(sum.array() / visits.array().max(1.0), 0.0);
}

GridPictures draw_grid_pictures(const Cmdp& m, const Policy& pi, const std::string& dir,
                                const std::string& tag, const IntrinsicMapParams& intrinsic) {
  const GridLayout g = grid_layout(m, m.name.empty() ? "model" : m.name);
  const Evaluation e = evaluate(m, pi);
  const std::filesystem::path folder(dir);
  GridPictures out;
  out.value_cost = (folder / "value_cost.png").string();
  out.cost = (folder / "cost.png").string();
  out.intrinsic = (folder / "intrinsic.png").string();
  out.actions = (folder / "actions.png").string();
  const plot::GridMarks marks = grid_marks(m, g);
  plot::heatmap(on_grid(g, e.V_C), "V_C" + tag, out.value_cost, {}, marks);
  plot::heatmap(on_grid(g, m.C.rowwise().mean()), "extrinsic cost c^E(s)" + tag, out.cost, {},
                marks);
  const Vec ci = intrinsic_by_state(m, pi, intrinsic, &out.memory_size);
  plot::heatmap(on_grid(g, ci),
                "mean c^I(s) of eq. 3, memory of " + std::to_string(out.memory_size) +
                    " unsafe of " + std::to_string(intrinsic.episodes) + " episodes" + tag,
                out.intrinsic, {}, marks);
  plot::heatmap(on_grid(g, e.V_R), "greedy action over V_R" + tag, out.actions,
                action_arrows(g, pi), marks);
  return out;
}

void plot_convergence(const ConvergeResult& r, const std::string& title, const std::string& path,
                      const plot::PlotOptions& options) {
  auto series = [](const std::string& name, const ErrorCurve& c) {
    plot::Series s;
    s.name = name;
    for (std::size_t i = 0; i < c.t.size(); ++i) {
      if (c.t[i] <= 0) continue;  // the start, t = 0, has no place on a log axis
      s.x.push_back(double(c.t[i]));
      s.y.push_back(c.error[i]);
    }
    return s;
  };
  plot::line_plot(
      {series("gamma_I < 1 to Q*_C", r.decaying), series("control to Q*_C", r.control_to_qc),
       series("control to Q*_EI", r.control_to_qei)},
      {"updates t", "||Q_t - Q*||_inf (control: gamma_I = 1)", true, true}, title, path, options);
}

void plot_underestimation(const UnderestimationResult& r, double confidence,
                          const std::string& title, const std::string& path,
                          const plot::PlotOptions& options) {
  auto bar = [](const std::string& name, const SeedStatistic& s) {
    return plot::Bar{name, s.mean, s.low, s.high};
  };
  const std::string y = "mean of Q - Q*_C (" + std::to_string(int(std::lround(confidence * 100))) +
                        "% Student-t interval)";
  plot::bar_chart({bar("plain, final", r.plain_final), bar("extr.-intr., final", r.ei_final),
                   bar("plain, during", r.plain_during), bar("extr.-intr., during", r.ei_during)},
                  y, title, path, options);
}

void plot_training(const std::vector<SafeTrainingTrace>& traces, const std::string& title,
                   const std::string& path, const plot::PlotOptions& options) {
  if (traces.empty()) throw InputError("plot_training", "no run to draw");
  plot::Panel cost, count;
  cost.title = "exact J_C of the policy that sampled iteration k";
  cost.axes = {"iteration k", "J_C", false, false};
  cost.references.push_back({"threshold d", traces.front().threshold});
  count.title = "cumulative constraint violations (exact J_C > d)";
  count.axes = {"iteration k", "violations", false, false};
  for (const SafeTrainingTrace& t : traces) {
    if (t.threshold != traces.front().threshold)
      throw InputError("plot_training", "the runs use different thresholds");
    plot::Series jc, v;
    jc.name = v.name = name_of(t.algorithm);
    jc.y = t.J_C;
    for (std::size_t k = 0; k < t.J_C.size(); ++k) {
      jc.x.push_back(double(k));
      v.x.push_back(double(k));
      v.y.push_back(double(t.violations[k]));
    }
    cost.series.push_back(std::move(jc));
    count.series.push_back(std::move(v));
  }
  plot::PlotOptions tall = options;
  tall.height_px = std::max(tall.height_px, 900);
  plot::stacked_plot({cost, count}, title, path, tall);
}

}  // namespace mice::cmdp
