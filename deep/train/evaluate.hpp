// Evaluation of a saved policy: fresh episodes with the run's frozen observation
// normalizer, stochastic or deterministic (the mean action).
#pragma once

#include <cstdint>
#include <string>

namespace mice::deep {

/// What to run.
struct EvalOptions {
  std::int64_t episodes = 10;  ///< episodes to run
  bool deterministic = false;  ///< act with the mean instead of sampling
  std::uint64_t seed = 12345;  ///< seed of the evaluation episodes and action noise
};

/// Mean and (population) standard deviation over the episodes.
struct EvalResult {
  std::int64_t episodes = 0, epoch = 0;
  double ret_mean = 0, ret_std = 0, cost_mean = 0, cost_std = 0, len_mean = 0;
};

/// Evaluates the policy of DIR/checkpoints/latest.json. Throws InputError for a bad
/// run directory or checkpoint, or episodes < 1.
EvalResult evaluate_run(const std::string& dir, const EvalOptions& options);

}  // namespace mice::deep
