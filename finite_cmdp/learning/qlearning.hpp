// Tabular extrinsic-intrinsic Q-learning of the cost value (paper eq. 6):
//   Q(s,a) <- (1 - alpha) Q(s,a) + alpha (c^E + c^I + gamma min_a' Q(s',a')),
// with step-size schedules, exploration policies, three sources of c^I and optional
// zero-mean noise on the targets (section 4.1). c^I = 0 gives plain min-based Q-learning.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "finite_cmdp/learning/sampler.hpp"
#include "finite_cmdp/model.hpp"
#include "lib/cost_model/intrinsic.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// Step size alpha_n(s, a) as a function of the number n of earlier updates of (s, a).
enum class StepSchedule {
  Constant,    ///< alpha
  Polynomial,  ///< 1 / (1 + n)^power (Robbins-Monro for power in (0.5, 1])
};
/// Names of StepSchedule's values (lib/params.hpp).
constexpr std::array<EnumName<StepSchedule>, 2> enum_names(StepSchedule) {
  return {{
      {StepSchedule::Constant, "constant"},
      {StepSchedule::Polynomial, "polynomial"},
  }};
}

/// Which (s, a) is updated next.
enum class Exploration {
  Pairs,          ///< i.i.d. uniform over S x A, next state from P (a generative model)
  Uniform,        ///< along trajectories from rho, uniform random actions
  EpsilonGreedy,  ///< along trajectories, greedy (min Q) with probability 1 - epsilon
};
/// Names of Exploration's values (lib/params.hpp).
constexpr std::array<EnumName<Exploration>, 3> enum_names(Exploration) {
  return {{
      {Exploration::Pairs, "pairs"},
      {Exploration::Uniform, "uniform"},
      {Exploration::EpsilonGreedy, "epsilon_greedy"},
  }};
}

/// Where the intrinsic cost c^I comes from.
enum class IntrinsicSource {
  None,    ///< c^I = 0: plain Q-learning with the extrinsic cost
  Table,   ///< c^I = h gamma_I^k g(s, a) for a given state-action table g
  Memory,  ///< eq. 3 against a flashbulb memory of this learner's unsafe episodes
};
/// Names of IntrinsicSource's values (lib/params.hpp).
constexpr std::array<EnumName<IntrinsicSource>, 3> enum_names(IntrinsicSource) {
  return {{
      {IntrinsicSource::None, "none"},
      {IntrinsicSource::Table, "table"},
      {IntrinsicSource::Memory, "memory"},
  }};
}

/// The k of gamma_I^k.
enum class DecayClock {
  Pair,    ///< k = number of earlier updates of the same (s, a) (the n of lemma 2)
  Global,  ///< k = number of earlier updates of any pair
};
/// Names of DecayClock's values (lib/params.hpp).
constexpr std::array<EnumName<DecayClock>, 2> enum_names(DecayClock) {
  return {{
      {DecayClock::Pair, "pair"},
      {DecayClock::Global, "global"},
  }};
}

/// Which bootstrap the target uses.
enum class TargetKind {
  Sampled,   ///< gamma min_a' Q(s', a') at the sampled s' (standard Q-learning)
  Expected,  ///< gamma min_a' E_s'[Q(s', a')], eq. 6 exactly as printed (uses P, slow)
};
/// Names of TargetKind's values (lib/params.hpp).
constexpr std::array<EnumName<TargetKind>, 2> enum_names(TargetKind) {
  return {{
      {TargetKind::Sampled, "sampled"},
      {TargetKind::Expected, "expected"},
  }};
}

/// The intrinsic schedule of the tabular learners: h and gamma_I of eq. 3 and the clock
/// that counts k in gamma_I^k.
struct IntrinsicSchedule : cost::IntrinsicDecay {
  /// The k of gamma_I^k. Default pair: eq. 6 and lemma 2 count updates of one pair.
  DecayClock clock = DecayClock::Pair;
};

/// Parameters of one learner. Defaults: the paper (eq. 3, table 1 for h and gamma_I,
/// IntrinsicSchedule); the rest are conventional tabular choices stated per field.
struct QLearningParams : IntrinsicSchedule {
  /// Step-size schedule. Default polynomial (Robbins-Monro, theorem 3 condition 6).
  StepSchedule schedule = StepSchedule::Polynomial;
  /// Constant step size. Default 0.1 (a common tabular choice).
  double alpha = 0.1;
  /// Exponent p of 1/(1+n)^p. Default 0.8, inside (0.5, 1] (docs/theory.md, theorem 3).
  double power = 0.8;
  /// Exploration. Default pairs: every pair is updated infinitely often (condition 1).
  Exploration exploration = Exploration::Pairs;
  /// Exploration rate of epsilon-greedy. Default 0.1.
  double epsilon = 0.1;
  /// Episode length of trajectory exploration (restart from rho). Default 100.
  Index episode_length = 100;
  /// Source of c^I. Default none (plain Q-learning).
  IntrinsicSource intrinsic = IntrinsicSource::None;
  /// Standard deviation of zero-mean Gaussian noise added to every Q(s', a') inside the
  /// min of the target (section 4.1). Default 0 (no noise).
  double noise_std = 0.0;
  /// Sampled or expected bootstrap. Default sampled.
  TargetKind target = TargetKind::Sampled;
  /// Initial value of every Q entry. Default 0.
  double initial_value = 0.0;
  /// Seed of the learner's random stream. Default 0.
  std::uint64_t seed = 0;
};

/// The keys h and gamma_I (cost::decay_table) and clock of the tabular learners.
const params::Table<IntrinsicSchedule>& schedule_table();

/// The keys of one learner with their ranges (the flags of `mice cmdp qlearn`).
const params::Table<QLearningParams>& qlearning_table();

/// Checks the parameters (and the c^I source's inputs); throws InputError naming the key's
/// flag (e.g. "--alpha: must be in (0, 1], got 2").
void validate(const QLearningParams& p);

/// What one update did, passed to an observer before Q(s, a) changes.
struct UpdateInfo {
  Index sa = 0;          ///< row index s * A + a of the updated pair
  Index next_state = 0;  ///< sampled s'
  double extrinsic = 0;  ///< c^E(s, a)
  double intrinsic = 0;  ///< c^I used
  double target = 0;     ///< the full target c^E + c^I + gamma * bootstrap
  double alpha = 0;      ///< the step size used
};

class QLearner;

namespace detail {
/// The observer of an unobserved run: does nothing, compiled away.
struct NoObserver {
  void operator()(const UpdateInfo&, const QLearner&) const {}
};
}  // namespace detail

/// The memory-driven c^I source: flashbulb memory keys and the (s, a) feature map.
struct MemorySource {
  /// Memory and eq. 3 keys (capacity, omega, latent_dim, ...). h and gamma_I come from
  /// QLearningParams. The tabular learner always evaluates eq. 3 exactly (the `generator`
  /// key is not used here: the table is small enough for the reference).
  cost::CostModelParams cost;
  /// Feature of each pair, (S*A) x F before the projection. Empty: one-hot of (s, a) when
  /// the model has no state features, else [phi(s), one-hot(a)].
  RowMat features;
};

/// The (s, a) features before the projection, (S*A) x F: `src.features` when given, else
/// [phi(s), one-hot(a)] when the model has state features, else one-hot of (s, a) (S*A
/// <= 4096). Throws InputError on a wrong row count or a too large one-hot map.
RowMat pair_features(const Cmdp& m, const MemorySource& src);

/// A tabular learner: the model is borrowed (must outlive the learner), Q and counts are
/// run data. Sampling uses FastRng and alias tables; the loop allocates nothing.
class QLearner {
 public:
  /// `g` (S x A, for IntrinsicSource::Table) and `memory` (for IntrinsicSource::Memory)
  /// are required by their source and ignored otherwise.
  QLearner(const Cmdp& m, const QLearningParams& p, const RowMat* g = nullptr,
           const MemorySource* memory = nullptr);
  ~QLearner();

  /// Performs `updates` more updates.
  void run(Index updates) {
    detail::NoObserver none;
    loop(updates, none);
  }

  /// Performs `updates` more updates, calling observer(info, *this) before each write.
  template <typename Observer>
  void run(Index updates, Observer& observer);

  /// The Q table, S x A (row-major, contiguous).
  const RowMat& Q() const { return Q_; }
  /// Number of updates of each pair so far, length S*A.
  const std::vector<std::int64_t>& counts() const;
  /// Total updates so far.
  Index updates() const { return total_; }
  /// Unsafe episodes stored so far (memory source only).
  Index memory_size() const;
  /// gamma min_a' E_s'[Q(s', a')] for pair row sa with the current table (eq. 6 as printed).
  double expected_bootstrap(Index sa) const;
  /// gamma min_a' Q(s', a') for next state s' with the current table.
  double sampled_bootstrap(Index next_state) const;

 private:
  struct Memory;
  template <typename Observer>
  void loop(Index updates, Observer& observer);
  Index choose_action(Index s, std::uint32_t u);
  double step_size(std::int64_t n) const;
  double noisy_bootstrap(Index next_state);
  double gaussian();
  double memory_label(Index sa);
  void end_episode();

  // Everything the loop reads or writes per pair except Q, in one 32-byte record.
  struct alignas(32) PairData {
    double cost = 0.0;         // c^E(s, a)
    double decay = 1.0;        // gamma_I^k of the pair clock
    std::int64_t count = 0;    // updates so far
    std::uint32_t begin = 0;   // first alias bucket of the pair's row of P
    std::uint32_t length = 0;  // buckets in that row
  };

  // Look-ahead of the i.i.d. pair draws (exploration = pairs): ring slots of the next
  // kRing updates hold the pair, its 32 sampling bits and, kNextAhead ahead, its s'.
  static constexpr std::int64_t kRing = 32, kPairAhead = 16, kNextAhead = 8;
  void fill_ring();

  const Cmdp& m_;
  QLearningParams p_;
  std::uint32_t ring_sa_[kRing] = {}, ring_u_[kRing] = {}, ring_next_[kRing] = {};
  RowMat Q_;
  std::vector<PairData> pair_;
  mutable std::vector<std::int64_t> counts_;  // filled from pair_ by counts()
  double global_decay_ = 1.0;                 // gamma_I^k of the global clock
  RowMat g_;
  AliasRows next_, start_;
  FastRng rng_;
  Index total_ = 0;
  std::vector<double> alpha_table_;  // 1/(1+n)^p for small n
  std::unique_ptr<Memory> memory_;
  Index state_ = 0, step_in_episode_ = 0;
  double gaussian_spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mice::cmdp

#include "finite_cmdp/learning/qlearning_loop.hpp"
