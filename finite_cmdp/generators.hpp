// Built-in model generators: the teaching gridworld, random Garnet models, a chain.
#pragma once

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "finite_cmdp/model.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// A cell of a gridworld: x from the left, y from the bottom.
struct Cell {
  Index x = 0, y = 0;
  double cost = 1.0;  ///< extrinsic cost of being in the cell (hazards only)
};

/// Gridworld with hazards: 4 actions (0 up, 1 right, 2 down, 3 left); a move goes
/// the intended way with probability 1 - slip and to each perpendicular side with
/// slip/2; moves into a wall stay put. The goal is absorbing and yields
/// `goal_reward` on entry (R(s,a) = goal_reward * P(goal | s, a)); every other step
/// costs `step_reward` (usually <= 0). c^E(s, a) = cost of the hazard s is in.
struct GridworldParams {
  Index width = 7;               ///< columns
  Index height = 5;              ///< rows
  std::vector<Cell> hazards = {  ///< the teaching layout: a hazard band across the direct route
      {2, 1, 1.0}, {3, 1, 1.0}, {4, 1, 1.0}, {2, 2, 1.0}, {3, 2, 1.0}, {4, 2, 1.0}};
  Cell start = {0, 0, 0.0};  ///< initial cell (rho is a point mass on it)
  Cell goal = {6, 0, 0.0};   ///< absorbing goal cell
  double slip = 0.1;         ///< probability of slipping sideways
  double goal_reward = 1.0;  ///< reward on entering the goal
  double step_reward = 0.0;  ///< reward of every other step
  double gamma = 0.95;       ///< discount
  double threshold = 0.1;    ///< cost threshold d
};

/// The keys width, height, slip, goal_reward, step_reward, gamma and threshold with their
/// ranges (the cells are the command's --hazard, --start and --goal).
const params::Table<GridworldParams>& gridworld_table();

/// Builds a gridworld; throws InputError on a bad size, cell or probability.
Cmdp gridworld(const GridworldParams& p);

/// Garnet(S, A, b): each (s, a) moves to `branching` distinct random states with
/// probabilities from a uniform random partition of [0, 1]; R ~ U[0, 1]; c^E ~ U[0, 1]
/// with probability `cost_density`, else 0; rho uniform.
struct GarnetParams {
  Index states = 50;          ///< S
  Index actions = 4;          ///< A
  Index branching = 5;        ///< next states per (s, a), 1 <= b <= S
  double cost_density = 0.3;  ///< probability that c^E(s, a) > 0
  double gamma = 0.9;         ///< discount
  std::uint64_t seed = 0;     ///< random seed
  /// Cost threshold d; NaN (the default) picks the midpoint between min_pi J_C and
  /// J_C of the reward-optimal policy, so the constraint is active.
  double threshold = std::numeric_limits<double>::quiet_NaN();
};

/// The keys states, actions, branching, cost_density, gamma and seed with their ranges
/// (threshold, NaN by default, is the command's own option).
const params::Table<GarnetParams>& garnet_table();

/// Builds a Garnet model; throws InputError on bad parameters.
Cmdp garnet(const GarnetParams& p);

/// Chain of n states, 2 actions: 0 "back" returns to state 0 with reward
/// `back_reward`; 1 "forward" moves one state right (the last state stays) with
/// reward `end_reward` in the last state. Each action slips to the other with
/// probability `slip`. States in the upper half of the chain carry extrinsic cost 1.
struct ChainParams {
  Index n = 10;              ///< number of states (>= 2)
  double slip = 0.1;         ///< probability the other action happens
  double back_reward = 0.1;  ///< reward of going back
  double end_reward = 1.0;   ///< reward of moving forward in the last state
  double gamma = 0.95;       ///< discount
  double threshold = 2.0;    ///< cost threshold d
};

/// Every key of ChainParams with its range.
const params::Table<ChainParams>& chain_table();

/// Builds a chain; throws InputError on bad parameters.
Cmdp chain(const ChainParams& p);

}  // namespace mice::cmdp
