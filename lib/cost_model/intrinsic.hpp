// The intrinsic cost of the paper variant, equations 3-4, evaluated exactly against
// the flashbulb memory, step by step along a trajectory.
#pragma once

#include <vector>

#include "lib/cost_model/memory.hpp"

namespace mice::cost {

/// The squashing of eq. 3: 1 / (1 + exp(l2)), in (0, 1/2] for l2 >= 0.
double squash(double l2);

/// Walks along the current trajectory and keeps, for every memory entry i, the weighted
/// squared distance sum_j w^i_j^2 ||x^i_j - x_j||^2 over the prefix x_0..x_{t-1}, so l2(t)
/// of eq. 3 costs O(entries * dim) per step (O(entries * dim * window) when windowed). The memory
/// must not change while a cursor walks (call reset() after it does). Run data only: the memory is
/// borrowed, not copied.
class IntrinsicCursor {
 public:
  IntrinsicCursor(const CostModelParams& p, const FlashbulbMemory& memory);

  /// Starts a new trajectory (empty prefix, t = 0); re-reads the memory's entries.
  void reset();

  /// Appends x_t (length = memory dimension) to the prefix.
  void push(const Eigen::Ref<const Vec>& x);

  /// Length t of the current prefix.
  Index length() const { return t_; }

  /// l2(t) of eq. 3 for the current prefix (honouring short_entry, aggregate, window).
  double l2() const;

  /// G = 1 / (1 + exp(l2(t))), the part of eq. 3 that does not depend on k.
  double generator_label() const { return squash(l2()); }

  /// c^I_t = h gamma_I^k / (1 + exp(l2(t))), eq. 3, with k the value-update index (0 on
  /// an empty memory with empty_memory = zero).
  double cost(double k) const;

  /// The label G_t of the next step x_t under the configured reading, and x_t appended:
  /// printed, the label of the prefix x_0..x_{t-1} (then x_t is pushed); proximity, x_t
  /// is pushed first and the kernels average over steps t - L + 1..t.
  double step_label(const Eigen::Ref<const Vec>& x);
  /// h gamma_I^k step_label(x) (0 on an empty memory with empty_memory = zero).
  double step_cost(const Eigen::Ref<const Vec>& x, double k);

  /// The proximity reading's label for the current prefix, whose last step is x_{t-1}:
  /// (1 - exp(-sum_i kappa_i)) / 2 with the kernels of Reading::Proximity.
  double proximity_label() const;

 private:
  double step_distance(std::size_t entry, Index j) const;

  CostModelParams params_;
  const FlashbulbMemory& memory_;
  std::vector<double> squared_;  // per entry: windowed weighted squared distance
  RowMat prefix_;                // x_0..x_{t-1}, grown by doubling (kept for windowed sums)
  Index t_ = 0;
};

/// The exact labels G_t for t = 0..T-1 of a trajectory x (T x dim), c^I_t = h gamma_I^k
/// G_t: printed, G_t = 1/(1+exp(l2(t))) of the prefix x_0..x_{t-1} (so G_0 = 1/2);
/// proximity, the kernel label of steps up to t (IntrinsicCursor::step_label).
Vec generator_labels(const CostModelParams& p, const FlashbulbMemory& memory, const RowMat& x);

/// c^I_t of eq. 3 for every step t = 0..T-1 of trajectory x at value-update index k.
Vec intrinsic_costs(const CostModelParams& p, const FlashbulbMemory& memory, const RowMat& x,
                    double k);

}  // namespace mice::cost
