// Episodes sampled from a tabular policy and the Monte-Carlo estimates the tabular safe
// policy optimizers (CPO, PIDLag and their MICE variants) learn from.
//
// Episodes have geometric length: after every step the episode goes on with probability
// gamma. The undiscounted sum of what follows a visit then has expectation Q^pi exactly,
// the visits of one episode are distributed as the discounted occupancy d^pi, and the
// episode's total cost is an unbiased estimate of J_C(pi), with no truncation bias.
#pragma once

#include <cstdint>
#include <vector>

#include "finite_cmdp/learning/sampler.hpp"
#include "finite_cmdp/model.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// How many episodes one iteration samples.
struct SamplingParams {
  /// Episodes per iteration (the N of the paper's algorithm 1, line 2). Default 200:
  /// about 4000 steps on the teaching gridworld (gamma 0.95), where the standard error
  /// of the estimated J_C is about a third of d = 0.1; a project choice.
  Index episodes = 200;
  /// Cap on one episode's length (a safeguard for gamma near 1; the expected length is
  /// 1 / (1 - gamma)). Default 100000.
  Index max_length = 100000;
};

/// The keys episodes and max_length with their ranges.
const params::Table<SamplingParams>& sampling_table();

/// Checks the parameters; throws InputError naming the field.
void validate(const SamplingParams& p);

/// The steps of a batch of episodes, one after the other. Run data, reused between
/// iterations (clear() keeps the capacity).
struct EpisodeBatch {
  std::vector<Index> state, action;  ///< s_t, a_t of every step
  std::vector<double> reward, cost;  ///< R(s_t, a_t), c^E(s_t, a_t)
  std::vector<Index> begin;          ///< first step of each episode, plus the total at the end

  /// Number of episodes.
  Index episodes() const { return begin.empty() ? 0 : Index(begin.size()) - 1; }
  /// Number of steps.
  Index steps() const { return Index(state.size()); }
  /// Empties the batch.
  void clear();
};

/// Draws episodes from a policy: s_0 ~ rho, a_t ~ pi(. | s_t), s_{t+1} ~ P(. | s_t, a_t),
/// and the episode ends after each step with probability 1 - gamma. Borrows the model.
class EpisodeSampler {
 public:
  EpisodeSampler(const Cmdp& m, std::uint64_t seed);

  /// Replaces `out` with `p.episodes` episodes of `pi`.
  void sample(const Policy& pi, const SamplingParams& p, EpisodeBatch& out);

 private:
  const Cmdp& m_;
  AliasRows next_, start_;
  FastRng rng_;
  std::vector<double> cumulative_;  // S x A running sums of pi, rebuilt per call
};

/// Monte-Carlo estimates from one batch. For a visited pair, Q(s, a) is the mean of the
/// undiscounted sums from that step to the end of its episode (every visit); an
/// unvisited action of a visited state gets the mean over all visits of the state (no
/// information: zero advantage); an unvisited state gets Q = 0. Then
/// V(s) = sum_a pi(a|s) Q(s, a) and A = Q - V, so sum_a pi(a|s) A(s, a) = 0 in every state.
struct Estimate {
  RowMat Q_R, Q_C;   ///< S x A
  RowMat A_R, A_C;   ///< S x A
  Vec V_R, V_C;      ///< length S
  RowMat intrinsic;  ///< mean c^I per visit of (s, a) (0 where not visited or not given)
  RowMat visits;     ///< number of visits of (s, a)
  Vec occupancy;     ///< visit frequencies of the states (sums to 1): the estimate of d^pi
  double J_R = 0.0;  ///< mean total reward per episode
  double J_C = 0.0;  ///< mean total extrinsic cost per episode
  double J_I = 0.0;  ///< mean total intrinsic cost per episode (0 when not given)
};

/// Computes the estimates of `batch` for policy `pi`. `intrinsic`, when not null, holds
/// c^I of every step (length batch.steps()); it enters `intrinsic` and J_I only.
void estimate(const Cmdp& m, const Policy& pi, const EpisodeBatch& batch,
              const std::vector<double>* intrinsic, Estimate& out);

}  // namespace mice::cmdp
