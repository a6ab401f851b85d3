#include "lib/cost_model/intrinsic.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::cost {

double squash(double l2) { return 1.0 / (1.0 + std::exp(l2)); }

IntrinsicCursor::IntrinsicCursor(const CostModelParams& p, const FlashbulbMemory& memory)
    : params_(p), memory_(memory) {
  validate(p);
  reset();
}

void IntrinsicCursor::reset() {
  squared_.assign(memory_.entries().size(), 0.0);
  t_ = 0;
}

double IntrinsicCursor::step_distance(std::size_t entry, Index j) const {
  const MemoryEntry& e = memory_.entries()[entry];
  const double w = e.weight[j];
  return w * w * (e.x.row(j) - prefix_.row(j)).squaredNorm();
}

void IntrinsicCursor::push(const Eigen::Ref<const Vec>& x) {
  // Grow the prefix storage geometrically (amortized, no per-step allocation).
  if (memory_.size() > 0 && x.size() != memory_.dim())
    throw InputError("cost.intrinsic", "step has dimension " + std::to_string(x.size()) +
                                           ", memory holds " + std::to_string(memory_.dim()));
  if (t_ > 0 && x.size() != prefix_.cols())
    throw InputError("cost.intrinsic", "step dimension changed within a trajectory");
  if (prefix_.cols() != x.size()) prefix_.resize(64, x.size());
  if (t_ >= prefix_.rows()) prefix_.conservativeResize(2 * prefix_.rows(), Eigen::NoChange);
  prefix_.row(t_) = x.transpose();

  // Whole prefix: add step t to every entry long enough to have it. Window: re-sum the
  // last `window` steps (a running difference would leave rounding residue that the
  // square root of eq. 3 magnifies when the true sum is 0).
  const Index j = t_++;
  if (params_.reading == Reading::Proximity) return;  // proximity_label reads the prefix
  for (std::size_t i = 0; i < squared_.size(); ++i) {
    const Index len = memory_.entries()[i].x.rows();
    if (params_.window == 0) {
      if (j < len) squared_[i] += step_distance(i, j);
      continue;
    }
    double sum = 0.0;
    for (Index k = std::max<Index>(0, t_ - params_.window); k < std::min(t_, len); ++k)
      sum += step_distance(i, k);
    squared_[i] = sum;
  }
}

double IntrinsicCursor::l2() const {
  // Sum (or average) the per-entry Euclidean norms of eq. 3.
  double total = 0.0;
  Index used = 0;
  for (std::size_t i = 0; i < squared_.size(); ++i) {
    if (params_.short_entry == ShortEntry::Skip && memory_.entries()[i].x.rows() < t_) continue;
    total += std::sqrt(squared_[i]);
    ++used;
  }
  if (params_.aggregate == Aggregate::Mean) return used > 0 ? total / double(used) : 0.0;
  return total;
}

double IntrinsicCursor::cost(double k) const {
  if (memory_.size() == 0 && params_.empty_memory == EmptyMemory::Zero) return 0.0;
  return params_.h * std::pow(params_.gamma_I, k) * generator_label();
}

double IntrinsicCursor::proximity_label() const {
  // kappa_i: the mean over the window's steps that entry i has of w_j exp(-d_j^2 / (2
  // sigma^2 D)); steps past the end of a short entry are left out of its mean.
  const Index last = t_ - 1, first = std::max<Index>(0, t_ - params_.proximity_window);
  const double dim = static_cast<double>(prefix_.cols());
  const double scale = 1.0 / (2.0 * params_.proximity_scale * params_.proximity_scale * dim);
  double total = 0.0;
  for (const MemoryEntry& e : memory_.entries()) {
    const Index end = std::min(last + 1, e.x.rows());
    if (end <= first) continue;
    double kernel = 0.0;
    for (Index j = first; j < end; ++j)
      kernel += e.weight[j] * std::exp(-scale * (e.x.row(j) - prefix_.row(j)).squaredNorm());
    total += kernel / static_cast<double>(end - first);
  }
  return 0.5 * (1.0 - std::exp(-total));
}

double IntrinsicCursor::step_label(const Eigen::Ref<const Vec>& x) {
  if (params_.reading == Reading::Proximity) {
    push(x);
    return proximity_label();
  }
  const double label = generator_label();
  push(x);
  return label;
}

double IntrinsicCursor::step_cost(const Eigen::Ref<const Vec>& x, double k) {
  const double label = step_label(x);
  if (memory_.size() == 0 && params_.empty_memory == EmptyMemory::Zero) return 0.0;
  return params_.h * std::pow(params_.gamma_I, k) * label;
}

Vec generator_labels(const CostModelParams& p, const FlashbulbMemory& memory, const RowMat& x) {
  IntrinsicCursor cursor(p, memory);
  Vec labels(x.rows());
  for (Index t = 0; t < x.rows(); ++t) labels[t] = cursor.step_label(x.row(t).transpose());
  return labels;
}

Vec intrinsic_costs(const CostModelParams& p, const FlashbulbMemory& memory, const RowMat& x,
                    double k) {
  if (memory.size() == 0 && p.empty_memory == EmptyMemory::Zero) return Vec::Zero(x.rows());
  return p.h * std::pow(p.gamma_I, k) * generator_labels(p, memory, x);
}

}  // namespace mice::cost
