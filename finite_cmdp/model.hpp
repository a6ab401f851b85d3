// The finite constrained MDP (paper section 3) and tabular policies.
#pragma once

#include <string>
#include <vector>

#include "lib/types.hpp"

namespace mice::cmdp {

/// The largest model the toolkit reads or generates: S * A state-action pairs (each of the
/// dense reward, cost and policy tables then takes 8 x 2^27 bytes = 1 GiB), checked before
/// anything is allocated.
inline constexpr Index kMaxPairs = Index{1} << 27;
/// The most transitions (non-zero entries of P) a generator writes.
inline constexpr Index kMaxTransitions = Index{1} << 30;

/// Throws InputError naming `where` unless states x actions is at most kMaxPairs (both
/// already >= 1).
void require_model_size(Index states, Index actions, const std::string& where);

/// A finite CMDP (S, A, P, R, C, rho, gamma, d). Immutable model data: learners and
/// solvers keep their run data elsewhere.
struct Cmdp {
  /// Number of states S.
  Index num_states = 0;
  /// Number of actions A (the same in every state).
  Index num_actions = 0;
  /// Transition matrix, (S*A) x S: row `sa(s, a)` is P(. | s, a).
  SpMat P;
  /// Reward R(s, a), S x A.
  RowMat R;
  /// Extrinsic cost c^E(s, a), S x A.
  RowMat C;
  /// Initial state distribution rho, length S.
  Vec rho;
  /// Discount factor gamma in [0, 1).
  double gamma = 0.99;
  /// Cost threshold d of the constraint J_C(pi) <= d.
  double threshold = 0.0;
  /// Optional model name (for reports).
  std::string name;
  /// Optional state names, empty or length S.
  std::vector<std::string> state_names;
  /// Optional state feature map phi(s), empty or S x F (used as MICE embeddings).
  RowMat features;

  /// Row of P holding the next-state distribution of (s, a).
  Index sa(Index s, Index a) const { return s * num_actions + a; }
};

/// A stochastic tabular policy pi(a | s): S x A, rows on the probability simplex.
using Policy = RowMat;

/// Probability-sum tolerance used when validating models and policies.
inline constexpr double kSimplexTolerance = 1e-10;

/// Checks every invariant of `m`: sizes agree, probabilities are finite and
/// non-negative, each row of P sums to 1, rho sums to 1, gamma in [0,1), costs
/// and rewards finite. Throws InputError naming the field and position
/// (prefixed with `where`, e.g. the file name).
void validate(const Cmdp& m, const std::string& where = "");

/// Checks that `pi` is an S x A policy of `m` with rows on the simplex.
void validate_policy(const Cmdp& m, const Policy& pi, const std::string& where = "policy");

/// The uniform policy pi(a|s) = 1/A.
Policy uniform_policy(const Cmdp& m);

/// The deterministic policy taking action `actions[s]` in state s.
Policy deterministic_policy(const Cmdp& m, const std::vector<Index>& actions);

}  // namespace mice::cmdp
