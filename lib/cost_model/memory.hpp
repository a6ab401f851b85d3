// The flashbulb memory of unsafe trajectories (paper section 4.2, docs/cost_model.md 1) and the
// fixed random projection that embeds state-action pairs.
#pragma once

#include <cstdint>
#include <vector>

#include "lib/cost_model/params.hpp"
#include "lib/types.hpp"

namespace mice::cost {

/// The fixed random projection x = R z (docs/cost_model.md 1): R has `latent_dim` rows of i.i.d.
/// N(0, 1) entries scaled by 1/sqrt(latent_dim), drawn once from `seed`. With
/// latent_dim = 0 the map is the identity. Immutable after construction.
class Projection {
 public:
  Projection(Index input_dim, Index latent_dim, std::uint64_t seed);

  /// Dimension of the embedded vectors.
  Index output_dim() const { return identity_ ? input_dim_ : R_.rows(); }
  /// Dimension of the raw vectors.
  Index input_dim() const { return input_dim_; }
  /// Embeds each row of `Z` (N x input_dim) into a row of the result (N x output_dim).
  RowMat apply(const RowMat& Z) const;
  /// The projection matrix (empty for the identity).
  const Mat& matrix() const { return R_; }

 private:
  Index input_dim_;
  bool identity_;
  Mat R_;
};

/// One stored unsafe trajectory: embedded steps, their extrinsic costs and eq. 4 weights.
struct MemoryEntry {
  RowMat x;                    ///< T x dim embedded state-action pairs x_0..x_{T-1}
  Vec cost;                    ///< c^E_j, length T
  Vec weight;                  ///< w_j of eq. 4: 1 where c^E_j > 0, omega otherwise
  double cumulative = 0.0;     ///< sum_j c^E_j
  std::uint64_t inserted = 0;  ///< insertion counter (0 for the first trajectory ever stored)
};

/// At most `capacity` unsafe trajectories. Entries are kept in insertion order (oldest
/// first); a full memory evicts by the rule of CostModelParams::eviction before storing.
class FlashbulbMemory {
 public:
  /// Validates `p` and keeps the memory keys (capacity, store_fraction, eviction, omega).
  explicit FlashbulbMemory(const CostModelParams& p);

  /// Whether a trajectory of cumulative cost `cumulative` is unsafe for threshold d:
  /// cumulative > store_fraction * d.
  bool is_unsafe(double cumulative, double threshold) const;

  /// Stores the trajectory (x: T x dim, cost: length T) when it is unsafe for `threshold`;
  /// returns whether it was stored.
  bool offer(const RowMat& x, const Vec& cost, double threshold);

  /// Stores the trajectory unconditionally (evicting first when full).
  void insert(const RowMat& x, const Vec& cost);

  /// Position (in entries()) of the entry the next insertion into a full memory removes.
  std::size_t victim() const;

  /// The stored entries, oldest first.
  const std::vector<MemoryEntry>& entries() const { return entries_; }
  /// Number of stored entries.
  Index size() const { return static_cast<Index>(entries_.size()); }
  /// Dimension of the embedded steps (0 while empty).
  Index dim() const { return entries_.empty() ? 0 : entries_.front().x.cols(); }

  /// The entries (steps packed as base64 doubles) and the insertion counter, exact.
  Json to_json() const;
  /// Restores what to_json wrote (weights and cumulative costs recomputed from the costs);
  /// throws InputError naming the field when it is malformed or exceeds the capacity.
  void load_json(const Json& j, const std::string& where);

 private:
  CostModelParams params_;
  std::vector<MemoryEntry> entries_;
  std::uint64_t counter_ = 0;
};

}  // namespace mice::cost
