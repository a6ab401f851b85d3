// The resolved configuration of a training run: every key with its default, set from
// built-in defaults, a JSON config file and key=value overrides, and validated.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deep/algos/buffer.hpp"
#include "deep/algos/cpo.hpp"
#include "deep/algos/mice.hpp"
#include "deep/algos/registry.hpp"
#include "lib/json_io.hpp"
#include "lib/nn/mlp.hpp"

namespace mice::deep {

/// Everything a run depends on. Defaults: OmniSafe's CPO.yaml / CPPOPID.yaml
/// (docs/parity.md 1.6, 2.1, 3.1); the algorithm-dependent ones are set by for_algorithm.
/// The settings of the algorithms' parts (cpo, ppo, pid, lagrange) come from PartParams.
struct TrainConfig : PartParams {
  std::string algo = "cpo";  ///< a name of algorithms() (registry.hpp)
  /// The preset the keys were started from (deep/train/preset.hpp; "" for none). Not a
  /// key: recorded in config.json beside the keys, which alone define the run.
  std::string preset;
  std::string env = "SafetyHopperVelocity-v1";  ///< task id (deep/envs/tasks.hpp)
  std::uint64_t seed = 0;                       ///< run seed (OmniSafe benchmark seeds 0,5,..)
  std::int64_t total_steps = 10'000'000;        ///< train_cfgs.total_steps (docs/parity.md 1.6)
  std::int64_t steps_per_epoch = 20'000;        ///< algo_cfgs.steps_per_epoch (docs/parity.md 1.6)
  std::int64_t num_envs = 1;                    ///< vector_env_nums (docs/parity.md 1.6)
  std::int64_t threads = 1;  ///< env-stepping threads; results do not depend on it
  /// Arithmetic of the networks' passes (nn::Precision; parameters, Adam and CPO's
  /// conjugate gradient stay double). Float: OmniSafe's networks are PyTorch float32, and
  /// it halves the update time here (docs/benchmarks.md); double for exact comparisons.
  nn::Precision precision = nn::Precision::kFloat;
  double cost_limit = 25.0;   ///< d (docs/parity.md 2.1 / 3.1: cost_limit 25)
  GaeParams gae = {};         ///< gamma, lam, lam_c, advantage normalization
  bool obs_normalize = true;  ///< docs/parity.md 1.2: obs_normalize True
  /// Standardize each step's reward with a running scalar normalizer before it enters the
  /// buffer (OmniSafe's RewardNormalize, docs/parity.md 1.2). Default false (CPO.yaml,
  /// CPPOPID.yaml); the MICE authors' MICE.yaml sets it (the mice-authors preset).
  bool reward_normalize = false;
  /// The same for each step's cost (OmniSafe's CostNormalize). Default false (CPO.yaml,
  /// CPPOPID.yaml); MICE.yaml sets it. Metrics/EpCost and J_C stay in raw units.
  bool cost_normalize = false;
  double critic_lr = 1e-3;         ///< Adam lr of both critics (CPO 1e-3, CPPOPID 3e-4)
  double critic_norm_coef = 1e-3;  ///< docs/parity.md 1.5: L2 coefficient of the critic loss
  /// Episodes averaged for EpRet/EpCost: 100, OmniSafe's default today (docs/parity.md
  /// 1.1); the code that made OmniSafe's benchmark table used 50.
  std::int64_t window_lens = 100;
  std::int64_t checkpoint_every =
      50;                ///< keep checkpoints/epoch_N.json every N epochs (0: only latest)
  MiceParams mice = {};  ///< the MICE cost model (the mice-* algorithms)
  /// A TD3-style cost value: max of two cost critics, each initialized and trained on
  /// its own (paper appendix C.2.4). Default false (OmniSafe's single critic).
  bool td3_cost_critic = false;
  /// Every N epochs, the cost critic's V_C(s_0) against the Monte Carlo discounted cost of
  /// fresh episodes (paper section 4.1, figures 2 and 5); 0: never (default).
  std::int64_t estimation_error_every = 0;
  /// Fresh episodes per estimate (the paper averages 1,000). Default 10.
  std::int64_t estimation_error_episodes = 10;
  /// Evaluation protocol (docs/deep.md "Evaluation"): eval_episodes fresh episodes with
  /// the mean action and as many with sampled actions, normalizer frozen, after the last
  /// epoch and every eval_every epochs (0: only after the last). OmniSafe's benchmark
  /// table evaluates after training with the mean action over 10 episodes.
  std::int64_t eval_every = 0;
  std::int64_t eval_episodes = 10;  ///< 10 (OmniSafe's evaluator); 0 turns evaluation off
  /// Under mpirun: false (default), each rank's minibatch is its batch_size / N share of
  /// the minibatch, so N ranks take the one-process update; true, each rank's minibatch
  /// is batch_size rows of its own share (a global minibatch of N x batch_size and N times
  /// fewer steps per pass), as in OmniSafe's distributed training (each process a
  /// DataLoader of batch_size over its steps_per_epoch / N rows, gradients averaged).
  bool minibatch_per_rank = false;

  /// The registry entry of `algo`.
  const AlgorithmInfo& info() const { return find_algorithm(algo, "algo"); }
  /// Defaults for `algo` (throws InputError naming the known algorithms).
  static TrainConfig for_algorithm(const std::string& algo);
  /// Number of epochs: total_steps / steps_per_epoch.
  std::int64_t epochs() const { return total_steps / steps_per_epoch; }
};

/// Sets one key from text ("key=value" on the command line). The value is parsed as the
/// key's type; throws InputError naming the key on an unknown key (for this algorithm),
/// a value of the wrong type, or a NaN/infinite number.
void set_key(TrainConfig& c, const std::string& key, const std::string& value,
             const std::string& where);
/// Applies "key=value".
void apply_assignment(TrainConfig& c, const std::string& assignment);
/// Applies each "key=value" in order; throws InputError naming the second one when a key
/// is given twice (a last-wins override on one command line is almost always a mistake).
void apply_assignments(TrainConfig& c, const std::vector<std::string>& assignments);
/// Sets every key of a JSON object (a config file: {"key": value, ...}, or a run's
/// config.json, whose "params" object is used); `where` names the file.
void apply_json(TrainConfig& c, const Json& j, const std::string& where);
/// Throws InputError naming the first key whose value is out of range.
void validate(const TrainConfig& c);
/// Throws InputError unless the run splits over `ranks` data-parallel processes: num_envs
/// a multiple of ranks (so at least one environment each), and the algorithm's minibatch
/// a multiple of ranks (each rank takes minibatch / ranks rows of its own share) unless
/// minibatch_per_rank.
void validate_ranks(const TrainConfig& c, int ranks);
/// Whether `key` is a key of `algo` (some keys belong to one family, or to MICE only).
bool is_key_of(const std::string& algo, const std::string& key);
/// Whether `key` is a key of any algorithm.
bool is_known_key(const std::string& key);
/// Every key of the algorithm with its value.
Json params_to_json(const TrainConfig& c);
/// One line per key: name, type, default and meaning (for --help and docs).
std::string describe_keys(const std::string& algo);

}  // namespace mice::deep
