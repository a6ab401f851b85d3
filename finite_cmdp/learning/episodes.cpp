#include "finite_cmdp/learning/episodes.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::cmdp {

const params::Table<SamplingParams>& sampling_table() {
  static const params::Table<SamplingParams> table = [] {
    params::Table<SamplingParams> t;
    t.add("episodes", &SamplingParams::episodes, "episodes per iteration")
        .in(params::Range::closed(1, 1e8))
        .add("max_length", &SamplingParams::max_length, "cap on one episode's length")
        .in(params::Range::closed(1, 1e9));
    return t;
  }();
  return table;
}

void validate(const SamplingParams& p) { sampling_table().check(p); }

void EpisodeBatch::clear() {
  state.clear();
  action.clear();
  reward.clear();
  cost.clear();
  begin.clear();
}

EpisodeSampler::EpisodeSampler(const Cmdp& m, std::uint64_t seed)
    : m_(m), next_(m.P), start_(m.rho), rng_(derive_seed(seed, 0)) {}

void EpisodeSampler::sample(const Policy& pi, const SamplingParams& p, EpisodeBatch& out) {
  validate(p);
  const Index S = m_.num_states, A = m_.num_actions;

  // Running sums of each row of pi, for inverse-CDF action draws.
  cumulative_.resize(static_cast<std::size_t>(S * A));
  for (Index s = 0; s < S; ++s) {
    double sum = 0.0;
    for (Index a = 0; a < A; ++a) cumulative_[s * A + a] = (sum += pi(s, a));
  }

  // Episodes of geometric length: go on after each step with probability gamma.
  out.clear();
  for (Index e = 0; e < p.episodes; ++e) {
    out.begin.push_back(out.steps());
    Index s = start_.sample(0, static_cast<std::uint32_t>(rng_.next()));
    for (Index t = 0; t < p.max_length; ++t) {
      const double u = rng_.uniform() * cumulative_[s * A + A - 1];
      Index a = 0;
      while (a + 1 < A && cumulative_[s * A + a] <= u) ++a;
      out.state.push_back(s);
      out.action.push_back(a);
      out.reward.push_back(m_.R(s, a));
      out.cost.push_back(m_.C(s, a));
      if (!(rng_.uniform() < m_.gamma)) break;
      s = next_.sample(m_.sa(s, a), static_cast<std::uint32_t>(rng_.next()));
    }
  }
  out.begin.push_back(out.steps());
}

void estimate(const Cmdp& m, const Policy& pi, const EpisodeBatch& batch,
              const std::vector<double>* intrinsic, Estimate& out) {
  const Index S = m.num_states, A = m.num_actions, E = batch.episodes();
  if (E < 1) throw InputError("estimate", "the batch holds no episode");
  if (intrinsic && Index(intrinsic->size()) != batch.steps())
    throw InputError("estimate", "intrinsic costs must have one entry per step");

  // Sums of the returns-to-go per pair and per state, visit counts, episode totals.
  RowMat sum_r = RowMat::Zero(S, A), sum_c = RowMat::Zero(S, A);
  out.intrinsic = RowMat::Zero(S, A);
  out.visits = RowMat::Zero(S, A);
  double total_r = 0.0, total_c = 0.0, total_i = 0.0;
  for (Index e = 0; e < E; ++e) {
    double go_r = 0.0, go_c = 0.0;
    for (Index t = batch.begin[e + 1] - 1; t >= batch.begin[e]; --t) {
      const Index s = batch.state[t], a = batch.action[t];
      go_r += batch.reward[t];
      go_c += batch.cost[t];
      sum_r(s, a) += go_r;
      sum_c(s, a) += go_c;
      out.visits(s, a) += 1.0;
      if (intrinsic) {
        out.intrinsic(s, a) += (*intrinsic)[t];
        total_i += (*intrinsic)[t];
      }
    }
    total_r += go_r;
    total_c += go_c;
  }

  // Q per visited pair; state means for the unvisited actions of visited states.
  out.Q_R = RowMat::Zero(S, A);
  out.Q_C = RowMat::Zero(S, A);
  for (Index s = 0; s < S; ++s) {
    const double n_s = out.visits.row(s).sum();
    if (n_s == 0.0) continue;
    const double mean_r = sum_r.row(s).sum() / n_s, mean_c = sum_c.row(s).sum() / n_s;
    for (Index a = 0; a < A; ++a) {
      const double n = out.visits(s, a);
      out.Q_R(s, a) = n > 0 ? sum_r(s, a) / n : mean_r;
      out.Q_C(s, a) = n > 0 ? sum_c(s, a) / n : mean_c;
      if (n > 0) out.intrinsic(s, a) /= n;
    }
  }

  // Values under pi, advantages, occupancy, returns.
  out.V_R = pi.cwiseProduct(out.Q_R).rowwise().sum();
  out.V_C = pi.cwiseProduct(out.Q_C).rowwise().sum();
  out.A_R = out.Q_R.colwise() - out.V_R;
  out.A_C = out.Q_C.colwise() - out.V_C;
  out.occupancy = out.visits.rowwise().sum() / double(batch.steps());
  out.J_R = total_r / double(E);
  out.J_C = total_c / double(E);
  out.J_I = total_i / double(E);
}

}  // namespace mice::cmdp
