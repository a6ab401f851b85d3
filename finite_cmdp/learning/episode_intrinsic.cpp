#include "finite_cmdp/learning/episode_intrinsic.hpp"

#include "finite_cmdp/learning/qlearning.hpp"
#include "lib/error.hpp"

namespace mice::cmdp {

EpisodeIntrinsic::EpisodeIntrinsic(const Cmdp& m, const cost::CostModelParams& p)
    : m_(m), params_(p), memory_(p) {  // the memory validates p
  if (p.variant != cost::Variant::Paper)
    throw InputError("cost.variant", "the tabular MICE cost implements the paper variant");
  const RowMat raw = pair_features(m, MemorySource{p, {}});
  const cost::Projection projection(raw.cols(), p.latent_dim, p.embed_seed);
  embedded_ = projection.apply(raw);
}

void EpisodeIntrinsic::process(const EpisodeBatch& batch, double threshold, double k,
                               std::vector<double>& out) {
  // Algorithm 1 line 3: the unsafe episodes of the batch join the memory.
  const Index dim = embedded_.cols();
  for (Index e = 0; e < batch.episodes(); ++e) {
    const Index b = batch.begin[e], T = batch.begin[e + 1] - b;
    steps_.resize(T, dim);
    costs_.resize(T);
    for (Index t = 0; t < T; ++t) {
      steps_.row(t) = embedded_.row(m_.sa(batch.state[b + t], batch.action[b + t]));
      costs_[t] = batch.cost[b + t];
    }
    memory_.offer(steps_, costs_, threshold);
  }

  // Line 4: c^I of every step, walking each episode with a cursor over the memory.
  cost::IntrinsicCursor cursor(params_, memory_);
  out.resize(static_cast<std::size_t>(batch.steps()));
  for (Index e = 0; e < batch.episodes(); ++e) {
    cursor.reset();
    for (Index t = batch.begin[e]; t < batch.begin[e + 1]; ++t)
      out[t] =
          cursor.step_cost(embedded_.row(m_.sa(batch.state[t], batch.action[t])).transpose(), k);
  }
}

}  // namespace mice::cmdp
