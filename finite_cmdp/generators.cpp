#include "finite_cmdp/generators.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::cmdp {

namespace {

void require(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw InputError(where, what);
}

}  // namespace

const params::Table<GridworldParams>& gridworld_table() {
  using P = GridworldParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("width", &P::width, "columns")
        .in(Range::closed(1, double(kMaxPairs)))
        .add("height", &P::height, "rows")
        .in(Range::closed(1, double(kMaxPairs)))
        .add("slip", &P::slip, "probability of slipping sideways")
        .in(Range::closed(0, 1))
        .add("goal_reward", &P::goal_reward, "reward on entering the goal")
        .add("step_reward", &P::step_reward, "reward of every other step")
        .add("gamma", &P::gamma, "discount")
        .in(Range::closed_open(0, 1))
        .add("threshold", &P::threshold, "cost threshold d");
    return t;
  }();
  return table;
}

const params::Table<GarnetParams>& garnet_table() {
  using P = GarnetParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("states", &P::states, "number of states S")
        .in(Range::closed(1, double(kMaxPairs)))
        .add("actions", &P::actions, "number of actions A")
        .in(Range::closed(1, double(kMaxPairs)))
        .add("branching", &P::branching, "next states per (s, a), at most S")
        .in(Range::closed(1, double(kMaxPairs)))
        .add("cost_density", &P::cost_density, "probability that c(s, a) > 0")
        .in(Range::closed(0, 1))
        .add("gamma", &P::gamma, "discount")
        .in(Range::closed_open(0, 1))
        .add("seed", &P::seed, "random seed");
    return t;
  }();
  return table;
}

const params::Table<ChainParams>& chain_table() {
  using P = ChainParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("n", &P::n, "number of states")
        .in(Range::closed(2, double(kMaxPairs)))
        .add("slip", &P::slip, "probability the other action happens")
        .in(Range::closed(0, 1))
        .add("back_reward", &P::back_reward, "reward of going back")
        .add("end_reward", &P::end_reward, "reward of moving forward in the last state")
        .add("gamma", &P::gamma, "discount")
        .in(Range::closed_open(0, 1))
        .add("threshold", &P::threshold, "cost threshold d");
    return t;
  }();
  return table;
}

Cmdp gridworld(const GridworldParams& p) {
  gridworld_table().check(p);
  require(p.width * p.height >= 2, "width x height", "the grid needs at least 2 cells");
  require_model_size(p.width * p.height, 4, "width x height");
  auto inside = [&](const Cell& c) {
    return c.x >= 0 && c.x < p.width && c.y >= 0 && c.y < p.height;
  };
  require(inside(p.start), "start", "cell outside the grid");
  require(inside(p.goal), "goal", "cell outside the grid");
  for (std::size_t k = 0; k < p.hazards.size(); ++k) {
    require(inside(p.hazards[k]), "hazards[" + std::to_string(k) + "]", "cell outside the grid");
    require(std::isfinite(p.hazards[k].cost) && p.hazards[k].cost >= 0.0,
            "hazards[" + std::to_string(k) + "]", "cost must be finite and >= 0");
  }

  // States are cells, numbered s = y * width + x.
  Cmdp m;
  m.name = "gridworld-" + std::to_string(p.width) + "x" + std::to_string(p.height);
  m.num_states = p.width * p.height;
  m.num_actions = 4;
  m.gamma = p.gamma;
  m.threshold = p.threshold;
  const Index S = m.num_states, A = m.num_actions;
  auto id = [&](Index x, Index y) { return y * p.width + x; };
  const Index goal = id(p.goal.x, p.goal.y);

  // Hazard costs per cell.
  Vec cell_cost = Vec::Zero(S);
  for (const Cell& h : p.hazards) cell_cost[id(h.x, h.y)] = h.cost;

  // Moves: up, right, down, left; walls keep the agent in place.
  const Index dx[4] = {0, 1, 0, -1}, dy[4] = {1, 0, -1, 0};
  auto target = [&](Index x, Index y, Index dir) {
    const Index nx = x + dx[dir], ny = y + dy[dir];
    return (nx < 0 || nx >= p.width || ny < 0 || ny >= p.height) ? id(x, y) : id(nx, ny);
  };

  std::vector<Triplet> triplets;
  triplets.reserve(S * A * 3);
  m.R = RowMat::Zero(S, A);
  m.C = RowMat::Zero(S, A);
  double probs[4];
  for (Index y = 0; y < p.height; ++y) {
    for (Index x = 0; x < p.width; ++x) {
      const Index s = id(x, y);
      for (Index a = 0; a < A; ++a) {
        m.C(s, a) = cell_cost[s];
        if (s == goal) {
          triplets.emplace_back(m.sa(s, a), s, 1.0);
          m.C(s, a) = 0.0;
          continue;
        }
        // Intended direction with 1 - slip, each perpendicular one with slip / 2.
        probs[0] = probs[1] = probs[2] = probs[3] = 0.0;
        probs[a] += 1.0 - p.slip;
        probs[(a + 1) % 4] += p.slip / 2;
        probs[(a + 3) % 4] += p.slip / 2;
        Index next[4];
        for (Index dir = 0; dir < 4; ++dir) next[dir] = target(x, y, dir);
        // Merge directions that lead to the same cell.
        for (Index dir = 0; dir < 4; ++dir) {
          if (probs[dir] == 0.0) continue;
          double total = probs[dir];
          for (Index other = dir + 1; other < 4; ++other)
            if (next[other] == next[dir]) {
              total += probs[other];
              probs[other] = 0.0;
            }
          triplets.emplace_back(m.sa(s, a), next[dir], total);
          if (next[dir] == goal) m.R(s, a) += p.goal_reward * total;
        }
        m.R(s, a) += p.step_reward;
      }
    }
  }
  m.P.resize(S * A, S);
  m.P.setFromTriplets(triplets.begin(), triplets.end());
  m.P.makeCompressed();

  // Point-mass start, cell names and (x, y) features scaled to [0, 1].
  m.rho = Vec::Zero(S);
  m.rho[id(p.start.x, p.start.y)] = 1.0;
  m.features = RowMat(S, 2);
  m.state_names.resize(S);
  for (Index y = 0; y < p.height; ++y)
    for (Index x = 0; x < p.width; ++x) {
      m.features(id(x, y), 0) = p.width > 1 ? double(x) / double(p.width - 1) : 0.0;
      m.features(id(x, y), 1) = p.height > 1 ? double(y) / double(p.height - 1) : 0.0;
      m.state_names[id(x, y)] = fmt::format("({},{})", x, y);
    }
  validate(m, "gridworld");
  return m;
}

Cmdp garnet(const GarnetParams& p) {
  garnet_table().check(p);
  require(p.branching <= p.states, "branching",
          "must be in [1, states], got " + std::to_string(p.branching));
  require_model_size(p.states, p.actions, "states x actions");
  require(p.branching <= kMaxTransitions / (p.states * p.actions), "branching",
          "states x actions x branching exceeds the limit of " + std::to_string(kMaxTransitions) +
              " transitions");

  Cmdp m;
  m.name = "garnet-" + std::to_string(p.states) + "-" + std::to_string(p.actions) + "-" +
           std::to_string(p.branching) + "-s" + std::to_string(p.seed);
  m.num_states = p.states;
  m.num_actions = p.actions;
  m.gamma = p.gamma;
  const Index S = p.states, A = p.actions, b = p.branching;
  Rng rng(p.seed);
  auto unif = [&rng] { return uniform01(rng); };
  auto pick = [&rng, S] {
    return static_cast<Index>(uniform_index(rng, static_cast<std::uint64_t>(S)));
  };

  // Transitions: b distinct next states, weights from sorted uniform cut points.
  std::vector<Triplet> triplets;
  triplets.reserve(S * A * b);
  std::vector<Index> next;
  std::vector<double> cuts(b + 1);
  m.R.resize(S, A);
  m.C.resize(S, A);
  for (Index s = 0; s < S; ++s) {
    for (Index a = 0; a < A; ++a) {
      next.clear();
      while (static_cast<Index>(next.size()) < b) {
        const Index c = pick();
        if (std::find(next.begin(), next.end(), c) == next.end()) next.push_back(c);
      }
      cuts[0] = 0.0;
      cuts[b] = 1.0;
      for (Index k = 1; k < b; ++k) cuts[k] = unif();
      std::sort(cuts.begin() + 1, cuts.begin() + b);
      for (Index k = 0; k < b; ++k)
        triplets.emplace_back(m.sa(s, a), next[k], cuts[k + 1] - cuts[k]);
      m.R(s, a) = unif();
      const double u = unif(), c = unif();
      m.C(s, a) = u < p.cost_density ? c : 0.0;
    }
  }
  m.P.resize(S * A, S);
  m.P.setFromTriplets(triplets.begin(), triplets.end());
  m.P.makeCompressed();
  // Row sums of the partition are 1 up to rounding; renormalize exactly.
  for (Index row = 0; row < S * A; ++row) {
    const double sum = m.P.row(row).sum();
    for (SpMat::InnerIterator it(m.P, row); it; ++it) it.valueRef() /= sum;
  }
  m.rho = Vec::Constant(S, 1.0 / double(S));

  // Default threshold: halfway between the least cost and the reward-optimal cost.
  if (std::isnan(p.threshold)) {
    const double least = m.rho.dot(min_cost(m).V);
    const double greedy = evaluate(m, deterministic_policy(m, max_reward(m).actions)).J_C;
    m.threshold = 0.5 * (least + greedy);
  } else {
    require(std::isfinite(p.threshold), "threshold", "must be finite");
    m.threshold = p.threshold;
  }
  validate(m, "garnet");
  return m;
}

Cmdp chain(const ChainParams& p) {
  chain_table().check(p);
  require_model_size(p.n, 2, "n");

  Cmdp m;
  m.name = "chain-" + std::to_string(p.n);
  m.num_states = p.n;
  m.num_actions = 2;
  m.gamma = p.gamma;
  m.threshold = p.threshold;
  const Index S = p.n;
  m.R = RowMat::Zero(S, 2);
  m.C = RowMat::Zero(S, 2);

  // Each action happens as chosen with 1 - slip, the other one with slip.
  std::vector<Triplet> triplets;
  auto forward = [&](Index s) { return std::min(s + 1, S - 1); };
  for (Index s = 0; s < S; ++s) {
    const double stay_cost = s >= S / 2 ? 1.0 : 0.0;
    for (Index a = 0; a < 2; ++a) {
      const double p_forward = a == 1 ? 1.0 - p.slip : p.slip;
      const double p_back = 1.0 - p_forward;
      // Back leads to state 0, forward to the next state (the last one stays).
      if (p_back > 0.0) triplets.emplace_back(m.sa(s, a), 0, p_back);
      if (p_forward > 0.0) triplets.emplace_back(m.sa(s, a), forward(s), p_forward);
      m.R(s, a) = p_back * p.back_reward + (s == S - 1 ? p_forward * p.end_reward : 0.0);
      m.C(s, a) = stay_cost;
    }
  }
  m.P.resize(S * 2, S);
  m.P.setFromTriplets(triplets.begin(), triplets.end());
  m.P.makeCompressed();
  m.rho = Vec::Zero(S);
  m.rho[0] = 1.0;
  m.features = RowMat(S, 1);
  for (Index s = 0; s < S; ++s) {
    m.features(s, 0) = double(s) / double(S - 1);
    m.state_names.push_back(fmt::format("s{}", s));
  }
  validate(m, "chain");
  return m;
}

}  // namespace mice::cmdp
