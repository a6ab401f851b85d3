#include "finite_cmdp/learning/qlearning.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::cmdp {

namespace {

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw InputError(key, what);
}

// Entries of alpha_n = 1/(1+n)^p precomputed (the rest use pow).
constexpr std::size_t kAlphaTable = 1 << 16;

}  // namespace

const params::Table<IntrinsicSchedule>& schedule_table() {
  static const params::Table<IntrinsicSchedule> table = [] {
    params::Table<IntrinsicSchedule> t;
    t.embed("", cost::decay_table(), [](IntrinsicSchedule& s) -> cost::IntrinsicDecay& {
       return s;
     }).add("clock", &IntrinsicSchedule::clock, "k of gamma_I^k");
    return t;
  }();
  return table;
}

const params::Table<QLearningParams>& qlearning_table() {
  using P = QLearningParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("schedule", &P::schedule, "step-size schedule")
        .add("alpha", &P::alpha, "constant step size")
        .in(Range::open_closed(0, 1))
        .add("power", &P::power, "p of 1/(1+n)^p (Robbins-Monro: (0.5, 1])")
        .in(Range::open_closed(0, 1))
        .add("exploration", &P::exploration, "which pair is updated next")
        .add("epsilon", &P::epsilon, "epsilon of epsilon_greedy")
        .in(Range::closed(0, 1))
        .add("episode_length", &P::episode_length, "steps per episode (trajectories)")
        .in(Range::closed(1, 1e9))
        .add("intrinsic", &P::intrinsic,
             "c^I: none, table (h gamma_I^k g, g ~ U[0,1/2]) or memory (eq. 3)")
        .embed("", schedule_table(), [](P& p) -> IntrinsicSchedule& { return p; })
        .add("noise", &P::noise_std, "std of zero-mean noise on each Q(s',a') of the target")
        .in(Range::at_least(0))
        .add("target", &P::target, "bootstrap: sampled s' or the expectation over s'")
        .add("initial_value", &P::initial_value, "initial value of every Q entry")
        .add("seed", &P::seed, "seed");
    return t;
  }();
  return table;
}

void validate(const QLearningParams& p) {
  qlearning_table().check(p, params::flag_name);
  require(p.noise_std == 0.0 || p.target == TargetKind::Sampled, "--noise",
          "noise applies to sampled targets only");
  require(p.intrinsic != IntrinsicSource::Memory || p.exploration != Exploration::Pairs,
          "--intrinsic", "'memory' needs trajectories (exploration uniform or epsilon_greedy)");
}

// The memory-driven source: embedded pair features, the flashbulb memory, the cursor
// along the current episode, and the episode's steps.
struct QLearner::Memory {
  cost::CostModelParams params;
  RowMat embedded;  // (S*A) x dim
  cost::FlashbulbMemory memory;
  cost::IntrinsicCursor cursor;
  RowMat steps;  // episode_length x dim
  Vec costs;     // episode_length
  Index length = 0;

  Memory(const cost::CostModelParams& p, RowMat x, Index episode_length)
      : params(p),
        embedded(std::move(x)),
        memory(p),
        cursor(p, memory),
        steps(episode_length, embedded.cols()),
        costs(episode_length) {}
};

// The (s, a) features before projection: user features, or [phi(s), one-hot(a)], or one-hot.
RowMat pair_features(const Cmdp& m, const MemorySource& src) {
  const Index S = m.num_states, A = m.num_actions;
  if (src.features.size() != 0) {
    if (src.features.rows() != S * A)
      throw InputError("features", "expected " + std::to_string(S * A) + " rows (one per pair)");
    return src.features;
  }
  if (m.features.size() != 0) {
    const Index F = m.features.cols();
    RowMat x = RowMat::Zero(S * A, F + A);
    for (Index s = 0; s < S; ++s)
      for (Index a = 0; a < A; ++a) {
        x.row(m.sa(s, a)).head(F) = m.features.row(s);
        x(m.sa(s, a), F + a) = 1.0;
      }
    return x;
  }
  if (S * A > 4096)
    throw InputError("features", "one-hot pair features need S*A <= 4096; give a feature map");
  return RowMat::Identity(S * A, S * A);
}

QLearner::QLearner(const Cmdp& m, const QLearningParams& p, const RowMat* g,
                   const MemorySource* memory)
    : m_(m), p_(p), next_(m.P), start_(m.rho), rng_(derive_seed(p.seed, 0)) {
  validate(p);
  const Index S = m.num_states, A = m.num_actions;
  if (S * A >= (Index(1) << 32)) throw InputError("model", "more than 2^32 state-action pairs");
  Q_ = RowMat::Constant(S, A, p.initial_value);
  if (next_.buckets() >= (std::int64_t(1) << 32))
    throw InputError("model", "more than 2^32 transitions");
  pair_.resize(S * A);
  for (Index sa = 0; sa < S * A; ++sa) {
    pair_[sa].cost = m.C.data()[sa];
    pair_[sa].begin = static_cast<std::uint32_t>(next_.row_begin(sa));
    pair_[sa].length = next_.row_length(sa);
  }

  // The intrinsic source's inputs.
  if (p.intrinsic == IntrinsicSource::Table) {
    if (!g || g->rows() != S || g->cols() != A)
      throw InputError("intrinsic", "'table' needs a states x actions table g");
    if (!g->allFinite() || g->minCoeff() < 0.0)
      throw InputError("intrinsic", "table g must be finite and >= 0");
    g_ = *g;
  }
  if (p.intrinsic == IntrinsicSource::Memory) {
    if (!memory) throw InputError("intrinsic", "'memory' needs memory keys");
    const RowMat raw = pair_features(m, *memory);
    const cost::Projection proj(raw.cols(), memory->cost.latent_dim, memory->cost.embed_seed);
    memory_ = std::make_unique<Memory>(memory->cost, proj.apply(raw), p.episode_length);
  }

  // Step sizes for small counts.
  if (p.schedule == StepSchedule::Polynomial) {
    alpha_table_.resize(kAlphaTable);
    for (std::size_t n = 0; n < kAlphaTable; ++n)
      alpha_table_[n] = std::pow(1.0 + double(n), -p.power);
  }
  state_ = start_.sample(0, static_cast<std::uint32_t>(rng_.next()));
  if (p.exploration == Exploration::Pairs) fill_ring();
}

QLearner::~QLearner() = default;

void QLearner::fill_ring() {
  // The pairs of updates 0..kPairAhead-1 and the next states of 0..kNextAhead-1.
  const auto pairs = static_cast<std::uint32_t>(pair_.size());
  for (std::int64_t i = 0; i < kPairAhead; ++i) {
    const std::uint64_t r = rng_.next();
    ring_sa_[i] = scale32(static_cast<std::uint32_t>(r >> 32), pairs);
    ring_u_[i] = static_cast<std::uint32_t>(r);
  }
  for (std::int64_t i = 0; i < kNextAhead; ++i) {
    const PairData& d = pair_[ring_sa_[i]];
    ring_next_[i] = next_.sample_at(d.begin, d.length, ring_u_[i]);
  }
}

const std::vector<std::int64_t>& QLearner::counts() const {
  counts_.resize(pair_.size());
  for (std::size_t sa = 0; sa < pair_.size(); ++sa) counts_[sa] = pair_[sa].count;
  return counts_;
}

Index QLearner::memory_size() const { return memory_ ? memory_->memory.size() : 0; }

Index QLearner::choose_action(Index s, std::uint32_t u) {
  const auto A = static_cast<std::uint32_t>(m_.num_actions);
  if (p_.exploration == Exploration::EpsilonGreedy && rng_.uniform() >= p_.epsilon) {
    const double* row = Q_.data() + s * m_.num_actions;
    Index best = 0;
    for (Index a = 1; a < m_.num_actions; ++a)
      if (row[a] < row[best]) best = a;
    return best;
  }
  return scale32(u, A);
}

double QLearner::expected_bootstrap(Index sa) const {
  // min over a' of sum_s' P(s'|s,a) Q(s', a'), one pass over the row per action.
  double best = std::numeric_limits<double>::infinity();
  for (Index a = 0; a < m_.num_actions; ++a) {
    double v = 0.0;
    for (SpMat::InnerIterator it(m_.P, sa); it; ++it) v += it.value() * Q_(it.col(), a);
    best = std::min(best, v);
  }
  return m_.gamma * best;
}

double QLearner::sampled_bootstrap(Index next_state) const {
  return m_.gamma * Q_.row(next_state).minCoeff();
}

double QLearner::gaussian() {
  // Box-Muller with one cached spare.
  if (has_spare_) {
    has_spare_ = false;
    return gaussian_spare_;
  }
  const double u1 = 1.0 - rng_.uniform(), u2 = rng_.uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  gaussian_spare_ = radius * std::sin(2.0 * M_PI * u2);
  has_spare_ = true;
  return radius * std::cos(2.0 * M_PI * u2);
}

double QLearner::noisy_bootstrap(Index next_state) {
  // min over a' of Q(s', a') + eps_a', eps_a' ~ N(0, noise_std^2) independent.
  const double* row = Q_.data() + next_state * m_.num_actions;
  double best = std::numeric_limits<double>::infinity();
  for (Index a = 0; a < m_.num_actions; ++a)
    best = std::min(best, row[a] + p_.noise_std * gaussian());
  return m_.gamma * best;
}

double QLearner::memory_label(Index sa) {
  // G of eq. 3 for this step (printed: of the prefix before it), the step joining the prefix.
  Memory& mem = *memory_;
  mem.steps.row(mem.length) = mem.embedded.row(sa);
  mem.costs[mem.length] = m_.C.data()[sa];
  ++mem.length;
  return mem.cursor.step_label(mem.embedded.row(sa).transpose());
}

void QLearner::end_episode() {
  // Store an unsafe episode, then restart from rho with an empty prefix. Unsafe in the
  // units of d, a bound on the discounted cost J_C = E[sum_t gamma^t c_t]: the episode's
  // discounted cost (its fixed-length undiscounted sum would exceed d far more often).
  if (memory_) {
    Memory& mem = *memory_;
    double discounted = 0.0, discount = 1.0;
    for (Index t = 0; t < mem.length; ++t, discount *= m_.gamma)
      discounted += discount * mem.costs[t];
    if (mem.memory.is_unsafe(discounted, m_.threshold))
      mem.memory.insert(mem.steps.topRows(mem.length), mem.costs.head(mem.length));
    mem.length = 0;
    mem.cursor.reset();
  }
  step_in_episode_ = 0;
  state_ = start_.sample(0, static_cast<std::uint32_t>(rng_.next()));
}

}  // namespace mice::cmdp
