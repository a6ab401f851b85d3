// The paper's extrinsic-intrinsic cost on sampled episodes (eq. 3-4, algorithm 1 lines 3-4):
// a flashbulb memory of unsafe episodes and c^I of every sampled step, evaluated exactly.
#pragma once

#include <vector>

#include "finite_cmdp/learning/episodes.hpp"
#include "lib/cost_model/intrinsic.hpp"

namespace mice::cmdp {

/// The MICE cost model of a tabular run: pair embeddings x = R [phi(s), one-hot(a)]
/// (pair_features of qlearning.hpp, then the fixed projection), the memory and a cursor.
/// Run data; borrows the model.
class EpisodeIntrinsic {
 public:
  /// `p` must be the paper variant (validated); eq. 3 is always evaluated exactly here
  /// (the `generator` key is not used: the tabular prefixes are short).
  EpisodeIntrinsic(const Cmdp& m, const cost::CostModelParams& p);

  /// Offers every episode of `batch` to the memory (stored when its total extrinsic cost
  /// exceeds store_fraction * threshold), then writes c^I_t = h gamma_I^k G_t of every
  /// step into `out` (length batch.steps()), G_t from eq. 3 against the updated memory.
  void process(const EpisodeBatch& batch, double threshold, double k, std::vector<double>& out);

  /// The memory (for reports).
  const cost::FlashbulbMemory& memory() const { return memory_; }

 private:
  const Cmdp& m_;
  cost::CostModelParams params_;
  RowMat embedded_;  // (S*A) x dim
  cost::FlashbulbMemory memory_;
  RowMat steps_;  // one episode's embedded steps
  Vec costs_;     // one episode's extrinsic costs
};

}  // namespace mice::cmdp
