// MICE in the deep module (paper section 4.2, algorithm 1, appendix A): after each rollout
// the flashbulb memory takes the epoch's unsafe paths, the intrinsic cost c^I of every
// step is computed against it, and the cost GAE runs on delta^EI_t = c^E_t + c^I_t +
// gamma V_C(s_{t+1}) - V_C(s_t) (eq. 19), so the cost critic learns V^EI and the cost
// advantage is A^EI. Both cost-model variants: `paper` (eq. 3-5) and `release` (the
// authors' released code, docs/parity.md 7). docs/deep.md walks through each step.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "deep/algos/buffer.hpp"
#include "deep/algos/common.hpp"
#include "lib/cost_model/generator.hpp"
#include "lib/cost_model/intrinsic.hpp"
#include "lib/cost_model/memory.hpp"
#include "lib/cost_model/release.hpp"
#include "lib/params.hpp"

namespace mice::deep {

/// What the constraint value of the update adds to J_C.
enum class ConstraintOffset {
  kIntrinsic,  ///< I_hat_k (paper variant) or the release offset: the linearized constraint at pi_k
  kNone,       ///< nothing: c = J_C(pi_k) - d as eq. 22 prints it
};
/// Names of ConstraintOffset's values (lib/params.hpp).
constexpr std::array<EnumName<ConstraintOffset>, 2> enum_names(ConstraintOffset) {
  return {{
      {ConstraintOffset::kIntrinsic, "intrinsic"},
      {ConstraintOffset::kNone, "none"},
  }};
}

/// The cost model's defaults in the deep module: the cost model's own (docs/cost_model.md 2),
/// except generator_epochs = 1: one pass of eq. 5 per epoch over the memory's steps (up to
/// 64 x 1000 rows). With it MICE takes 7.9% of an epoch over a 1e7 Hopper run
/// (docs/benchmarks.md); the tabular default of 20 passes was not measured here.
cost::CostModelParams deep_cost_model_defaults();

/// MICE's keys in the deep module (`mice.<key>` on the command line).
struct MiceParams {
  cost::CostModelParams model = deep_cost_model_defaults();  ///< the cost model (both variants)
  /// The constraint value: J_C - d + offset (docs/deep.md). Default: the intrinsic offset.
  ConstraintOffset offset = ConstraintOffset::kIntrinsic;
  /// > 0: the ablation of the paper's figure 6: no c^I at all, this constant added to the
  /// cost value of the constraint instead. Default 0 (off); the paper uses 5, 10, 15.
  double constant = 0.0;
};

/// Throws InputError naming the key (`mice.<key>`) of the first bad value.
void validate(const MiceParams& p);

/// One path of an epoch's rollout: buffer rows [begin, end) of one environment (an episode
/// from its first step, ended by termination, truncation or the end of the epoch), and the
/// cost critic's value of what it bootstraps from (0 after a termination).
struct PathSpan {
  Index env = 0, begin = 0, end = 0;
  double boot_c = 0.0;
};

/// MICE's run data: the memory (one flashbulb memory, or one kNN memory and one beta per
/// environment), the generator G_phi, and scratch allocated once. Per epoch: apply(), then
/// log(). Part of the checkpoint (state / load_state), so a resumed run is bit-exact.
///
/// Data parallelism: with several ranks each holds its own block of the environments
/// (global indices first_env, ..., first_env + num_envs - 1) and its own buffer rows.
/// The paper variant's memory takes the unsafe paths of every rank in the one-process
/// order, so every rank holds the same memory and G_phi; the release variant's memories
/// and betas are per environment and stay with their rank. Offsets and statistics are
/// sums over the ranks, so every rank computes the same numbers as one process would
/// (up to the order of the sums).
class MiceCost {
 public:
  /// For `num_envs` environments of a rollout of `steps_per_env` steps, observations of
  /// `obs_dim` and actions of `act_dim`; episodes of at most `max_episode_steps` (the
  /// c^I-by-step profile); random streams derived from `seed`.
  /// `comm`: the data-parallel ranks; `first_env`: this rank's first environment.
  /// `pool`: threads for the labels of eq. 5's memory (none: this thread);
  /// `precision`: G_phi's passes (nn::Precision).
  MiceCost(const MiceParams& p, Index num_envs, Index steps_per_env, Index obs_dim, Index act_dim,
           Index max_episode_steps, std::uint64_t seed, Comm& comm = serial_comm(),
           Index first_env = 0, ThreadPool* pool = nullptr,
           nn::Precision precision = nn::Precision::kDouble);
  // The cursor points into the memory: neither copied nor moved.
  MiceCost(const MiceCost&) = delete;
  MiceCost& operator=(const MiceCost&) = delete;

  /// Algorithm 1's MICE step for epoch k = `epoch` (0-based) after the critics' values are
  /// in the buffer: updates the memory with the epoch's paths, writes the per-row intrinsic
  /// term of the cost GAE into buffer.intrinsic() (c^I_t; beta_t c^I_t in the release
  /// variant) and returns the constraint offset (I_hat_k, the release offset, the
  /// ablation's constant, or 0 for offset = none).
  double apply(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
               double cost_limit, double gamma);

  /// The epoch's MICE/* columns (mean and max c^I, memory size, share of steps with
  /// c^I > 1e-6, the offset, beta, the generator's loss).
  void log(LogRow& row) const;
  /// Mean c^I by step index within the episode, in bins of kStepBin steps (NaN where no
  /// step fell in a bin this epoch).
  const Vec& by_step() const { return by_step_; }
  static constexpr Index kStepBin = 50;

  /// Every rank's state in one document (a collective: every rank calls it).
  Json state() const;
  /// Restores what state() wrote (this rank takes its environments' part); throws
  /// InputError naming the field otherwise.
  void load_state(const Json& j, const std::string& where);

 private:
  void apply_paper(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
                   double cost_limit, double gamma);
  void apply_release(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
                     double gamma);
  // Rows of one path as embedded steps x_t = R [s_t; a_t] into x_ (top rows).
  void embed_path(const RolloutBuffer& buffer, const PathSpan& path);
  void summarize(const RolloutBuffer& buffer, const std::vector<PathSpan>& paths);
  // Inserts the unsafe paths of every rank into memory_ in the one-process order.
  void store_unsafe_paths(const RolloutBuffer& buffer, const std::vector<PathSpan>& paths,
                          double cost_limit);

  MiceParams params_;
  Index obs_dim_ = 0, act_dim_ = 0;
  Comm* comm_ = nullptr;
  ThreadPool* pool_ = nullptr;  // for G_phi's labels, or none
  Index first_env_ = 0;
  std::vector<double> send_, gathered_;  // scratch of Comm::gather_concat, grown as needed
  // Paper variant.
  cost::Projection projection_;
  cost::FlashbulbMemory memory_;
  std::unique_ptr<cost::IntrinsicGenerator> generator_;  // generator = network
  std::unique_ptr<cost::IntrinsicCursor> cursor_;        // over memory_
  RowMat raw_, x_;                                       // one path: [s; a] and embedded
  // Release variant, one per environment.
  cost::ReleaseEmbedding embedding_;
  std::vector<cost::KnnMemory> knn_;
  std::vector<cost::AdaptiveBeta> beta_;
  Vec emb_, ci_;
  // The epoch's statistics.
  double offset_ = 0.0, ci_mean_ = 0.0, ci_max_ = 0.0, active_ = 0.0, generator_loss_ = 0.0;
  double stored_ = 0.0;
  Vec by_step_, bin_count_;
};

}  // namespace mice::deep
