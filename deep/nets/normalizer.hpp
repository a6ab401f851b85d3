// Running mean and variance of observations (or of scalar rewards and costs), merged
// batch by batch, and normalization with a floor on the std and a clip.
#pragma once

#include <string>

#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// Normalizer settings (docs/parity.md 1.2: OmniSafe's ObsNormalize).
struct NormalizerParams {
  double clip = 5.0;        ///< outputs clipped to [-clip, clip] (docs/parity.md 1.2: +-5)
  double std_floor = 1e-2;  ///< the std used is max(std, std_floor) (docs/parity.md 1.2: 1e-2)
};

/// Running statistics with Chan et al.'s parallel update: a batch with count n_b, mean
/// m_b and sum of squared deviations M2_b merges into (n, m, M2) as
///   n' = n + n_b, m' = m + d n_b / n', M2' = M2 + M2_b + d^2 n n_b / n', d = m_b - m.
/// The variance is M2 / (n - 1) (unbiased). Updating allocates nothing.
class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  /// Empty statistics for `dim` features; validates the settings (InputError).
  explicit RunningNormalizer(Index dim, const NormalizerParams& params = {});

  Index dim() const { return mean_.size(); }
  const NormalizerParams& params() const { return params_; }
  /// Samples seen.
  Index count() const { return count_; }
  const Vec& mean() const { return mean_; }
  /// Sum of squared deviations from the mean.
  const Vec& sum_squares() const { return m2_; }
  /// M2 / (count - 1); ones while count <= 1.
  Vec variance() const;
  /// max(sqrt(variance), std_floor) per feature: what normalize divides by.
  const Vec& std() const { return std_; }

  /// Adds a batch (rows = samples, dim columns).
  void update(const nn::ConstBatchRef& batch);
  /// Adds the statistics of another normalizer of the same dimension.
  void merge(const RunningNormalizer& other);

  /// out = clip((in - mean) / std, -clip, clip); while count <= 1 out = in unchanged
  /// (OmniSafe returns the very first sample raw, docs/parity.md 1.2). `out` may alias `in`.
  void normalize(const nn::ConstBatchRef& in, nn::BatchRef out) const;

  /// Settings and statistics (exact doubles).
  Json to_json() const;
  /// Reads what to_json wrote; throws InputError naming the bad field under `where`.
  static RunningNormalizer from_json(const Json& j, const std::string& where);

 private:
  void merge_moments(Index n_b, const Vec& mean_b, const Vec& m2_b);
  void refresh_std();

  NormalizerParams params_;
  Index count_ = 0;
  Vec mean_, m2_, std_, inv_std_;
  Vec batch_mean_, batch_m2_;  // scratch for update
};

}  // namespace mice::deep
