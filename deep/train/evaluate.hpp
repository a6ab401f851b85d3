// Evaluation of a policy: fresh episodes with the run's frozen observation normalizer,
// stochastic or deterministic (the mean action). `mice eval` evaluates a saved run;
// training runs the evaluation protocol (eval_every, eval_episodes) and writes
// DIR/eval.csv and DIR/eval.json.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deep/algos/common.hpp"
#include "lib/json_io.hpp"

namespace mice::deep {

class Trainer;
struct TrainConfig;

/// What to run.
struct EvalOptions {
  std::int64_t episodes = 10;  ///< episodes to run
  bool deterministic = false;  ///< act with the mean instead of sampling
  std::uint64_t seed = 12345;  ///< seed of the evaluation episodes and action noise
};

/// Mean and (population) standard deviation over the episodes, and each episode's own.
struct EvalResult {
  std::int64_t episodes = 0, epoch = 0;
  double ret_mean = 0, ret_std = 0, cost_mean = 0, cost_std = 0, len_mean = 0;
  /// Per episode, in order (empty when read from an eval.csv written before they were
  /// kept): return, cost, length.
  std::vector<double> rets, costs, lens;
};

/// Evaluates the current policy of `trainer` (its normalizer frozen) on fresh
/// environments of its task; the trainer is not changed. Throws InputError when
/// episodes < 1.
EvalResult evaluate_policy(const Trainer& trainer, const EvalOptions& options);

/// Evaluates the policy of DIR/checkpoints/latest.json. Throws InputError for a bad
/// run directory or checkpoint, or episodes < 1.
EvalResult evaluate_run(const std::string& dir, const EvalOptions& options);

/// One evaluation of the protocol: the same episodes (same seeds) with the mean action
/// and with sampled actions.
struct EvalPoint {
  std::int64_t epoch = 0, steps = 0;  ///< the policy's epoch and environment steps
  std::uint64_t seed = 0;             ///< the evaluation seed (from the run seed)
  EvalResult mean_action, sampled;
  double seconds = 0;  ///< wall time of both
};

/// The evaluation seed of a run (derived from its seed).
std::uint64_t eval_seed(const TrainConfig& config);

/// True when the protocol evaluates after `epoch` (1-based): every eval_every epochs and
/// after the last, unless eval_episodes is 0.
bool eval_due(const TrainConfig& config, std::int64_t epoch);

/// Runs the protocol on the trainer's current policy: eval_episodes episodes each way,
/// seeded from the run seed (the same episodes at every epoch).
EvalPoint evaluate_protocol(const Trainer& trainer);

/// The eval.csv row of a point: Train/Epoch, TotalEnvSteps, Eval/Episodes, then
/// Eval/MeanAction/{EpRet,EpRetStd,EpCost,EpCostStd,EpLen}, the same for Eval/Sampled,
/// Time/Eval, and then each episode's values: Eval/MeanAction/EpRet/k, EpCost/k and
/// EpLen/k for k = 0..episodes-1, the same for Eval/Sampled (a tail episode can be read
/// back).
LogRow eval_row(const EvalPoint& point);

/// The point of an eval.csv row (`columns` its header); throws InputError naming `where`
/// when a column is missing. The per-episode columns are read when present.
EvalPoint eval_point(const std::vector<std::string>& columns, const std::vector<double>& values,
                     const TrainConfig& config, const std::string& where);

/// eval.json: the point with both modes, named fields.
Json eval_json(const EvalPoint& point);

}  // namespace mice::deep
