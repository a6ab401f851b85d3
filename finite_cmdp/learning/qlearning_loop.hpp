// The inner loop of QLearner (included by qlearning.hpp; templated on the observer so
// the unobserved loop has no call in it).
#pragma once

#include <cmath>

namespace mice::cmdp {

template <typename Observer>
void QLearner::run(Index updates, Observer& observer) {
  loop(updates, observer);
}

template <typename Observer>
void QLearner::loop(Index updates, Observer& observer) {
  const Index A = m_.num_actions;
  const auto pairs = static_cast<std::uint32_t>(m_.num_states * A);
  const bool along_trajectory = p_.exploration != Exploration::Pairs;
  const bool pair_clock = p_.clock == DecayClock::Pair;
  const bool intrinsic = p_.intrinsic != IntrinsicSource::None;
  PairData* pd = pair_.data();
  double* q = Q_.data();

  for (Index i = 0; i < updates; ++i) {
    // Pick the pair and s' (one 64-bit draw: high word for the pair or action, low for s').
    Index sa, next;
    if (along_trajectory) {
      const std::uint64_t r = rng_.next();
      sa = state_ * A + choose_action(state_, static_cast<std::uint32_t>(r >> 32));
      next = next_.sample_at(pd[sa].begin, pd[sa].length, static_cast<std::uint32_t>(r));
    } else {
      // i.i.d. pairs are known in advance: draw kPairAhead updates ahead and prefetch the
      // pair's data, sample s' kNextAhead ahead and prefetch its Q row, so the cache misses
      // of one update overlap the work of the others.
      const std::int64_t now = total_;
      const std::size_t far = (now + kPairAhead) & (kRing - 1);
      const std::uint64_t r = rng_.next();
      ring_sa_[far] = scale32(static_cast<std::uint32_t>(r >> 32), pairs);
      ring_u_[far] = static_cast<std::uint32_t>(r);
      __builtin_prefetch(pd + ring_sa_[far]);
      __builtin_prefetch(q + ring_sa_[far], 1);
      const std::size_t near = (now + kNextAhead) & (kRing - 1);
      const PairData& dn = pd[ring_sa_[near]];
      ring_next_[near] = next_.sample_at(dn.begin, dn.length, ring_u_[near]);
      __builtin_prefetch(q + static_cast<Index>(ring_next_[near]) * A);
      sa = ring_sa_[now & (kRing - 1)];
      next = ring_next_[now & (kRing - 1)];
    }
    PairData& d = pd[sa];

    // Intrinsic cost h gamma_I^k G.
    double ci = 0.0, decay = 1.0;
    if (intrinsic) {
      decay = pair_clock ? d.decay : global_decay_;
      const double G = p_.intrinsic == IntrinsicSource::Table ? g_.data()[sa] : memory_label(sa);
      ci = p_.h * decay * G;
    }

    // Target and step.
    double bootstrap;
    if (p_.target == TargetKind::Expected) {
      bootstrap = expected_bootstrap(sa);
    } else if (p_.noise_std > 0.0) {
      bootstrap = noisy_bootstrap(next);
    } else {
      const double* row = q + next * A;
      double best = row[0];
      for (Index a = 1; a < A; ++a) best = row[a] < best ? row[a] : best;
      bootstrap = m_.gamma * best;
    }
    const double target = d.cost + ci + bootstrap;
    const double alpha = step_size(d.count);
    observer(UpdateInfo{sa, next, d.cost, ci, target, alpha}, *this);
    q[sa] = (1.0 - alpha) * q[sa] + alpha * target;

    // Counters, decay, and the trajectory.
    ++d.count;
    if (intrinsic) (pair_clock ? d.decay : global_decay_) = decay * p_.gamma_I;
    ++total_;
    if (along_trajectory) {
      state_ = next;
      if (++step_in_episode_ >= p_.episode_length) end_episode();
    }
  }
}

inline double QLearner::step_size(std::int64_t n) const {
  if (p_.schedule == StepSchedule::Constant) return p_.alpha;
  if (n < static_cast<std::int64_t>(alpha_table_.size())) return alpha_table_[n];
  return std::pow(1.0 + static_cast<double>(n), -p_.power);
}

}  // namespace mice::cmdp
