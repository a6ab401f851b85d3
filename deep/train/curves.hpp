// Learning curves of finished or running training runs: progress.csv files read back,
// grouped by algorithm and task, and reduced to mean and standard deviation across
// seeds per epoch (the paper's and OmniSafe's figures).
#pragma once

#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/stats/stats.hpp"

namespace mice::deep {

/// One column of progress.csv per epoch, with its header.
struct ProgressTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< rows[epoch][column]
  /// Index of column `name`; throws InputError naming `where` when absent.
  std::size_t column(const std::string& name, const std::string& where) const;
};

/// Reads a progress.csv (numbers or nan); throws InputError with the line on bad rows.
ProgressTable read_progress(const std::string& path);

/// Curves of one group of runs (same algorithm and task, any seeds).
struct CurveGroup {
  std::string label;                  ///< "cpo SafetyHopperVelocity-v1"
  std::string algo, env;              ///< the runs' algorithm and task
  double cost_limit = 0.0;            ///< the runs' d
  std::vector<std::string> dirs;      ///< the runs
  std::vector<std::string> binaries;  ///< per run: config.json's git_revision
  Json settings;  ///< the keys that define the group (all but seed and bookkeeping) and algo
  std::vector<double> steps;  ///< TotalEnvSteps per epoch (common prefix)
  std::vector<double> ret_mean, ret_std, cost_mean, cost_std;  ///< across seeds, NaNs skipped
  std::vector<int> ret_count;  ///< seeds with a finite EpRet at each epoch
  /// Summed violation over training: per run, the sum over epochs of
  /// max(0, EpCost - d) (epochs without an episode skipped); mean and std across seeds.
  double violation_mean = 0.0, violation_std = 0.0;
  /// Per run (in `dirs` order): the summed violation, the share of epochs whose EpCost
  /// exceeds d (of the epochs with an episode), and EpRet / EpCost of the last common
  /// epoch (the training window).
  std::vector<double> violation_per_run, above_share_per_run, final_ret_per_run, final_cost_per_run;
  /// Per run: the share of epochs above d in the first and in the second half of the
  /// common epochs (1-250 and 251-500 of a 1e7 run).
  std::vector<double> above_share_first_half, above_share_second_half;
  /// The cost-value estimation error (Estimate/Error, paper section 4.1) at the epochs
  /// where every run of the group has one; empty when the runs did not estimate it.
  std::vector<double> est_steps, est_mean, est_std;
  /// The evaluation protocol (eval.csv) at the epochs every run of the group evaluated,
  /// across seeds: mean action and sampled. Empty when a run has no eval.csv.
  std::vector<double> eval_steps;
  std::vector<double> eval_ret_mean, eval_ret_std, eval_cost_mean, eval_cost_std;
  std::vector<double> eval_sampled_ret_mean, eval_sampled_cost_mean;
  /// Per run (in `dirs` order), the mean-action EpRet and EpCost of its last common
  /// evaluation (for tests across seeds); empty when eval_steps is.
  std::vector<double> eval_final_ret, eval_final_cost;
};

/// Groups the runs in `dirs` by algorithm, task and settings (all keys but seed and
/// those that do not change training: threads, checkpoint_every, eval_*,
/// estimation_error_*), in order of first appearance, and reduces each group
/// over the epochs every run of the group has finished. Groups of the same algorithm
/// and task are labelled with the keys in which they differ. The standard deviation is
/// the population one (divide by the number of seeds). Throws InputError for a
/// directory that is not a run or a run without rows.
std::vector<CurveGroup> learning_curves(const std::vector<std::string>& dirs);

/// One metric of a MICE group against its base algorithm's group on the same task:
/// Welch's t-test of treatment minus base over the seeds (lib/stats).
struct Comparison {
  std::string metric;                   ///< e.g. "summed violation"
  std::size_t base = 0, treatment = 0;  ///< indices into the groups
  std::vector<double> base_values, treatment_values;
  stats::WelchResult welch;
  double permutation_p = 1.0;   ///< exact permutation test of the difference in means
  double mann_whitney_p = 1.0;  ///< exact Mann-Whitney test
  stats::Interval bootstrap;    ///< percentile bootstrap interval of the difference
  double holm_p = 1.0;          ///< Welch's p adjusted by Holm over the family
  std::size_t family = 0;       ///< comparisons in the family (every one of the call)
  /// What the two groups differ in besides the algorithm and seed (keys, "binary"); ""
  /// for a like-for-like comparison.
  std::string differs;
};

/// For every MICE group with at least 2 runs, the first group of its base algorithm
/// (registry: cpo for mice-cpo) on the same task with at least 2 runs: summed
/// violation, share of epochs above d, final training-window EpCost and EpRet, and,
/// when both groups evaluated, the last common mean-action evaluation's EpCost and
/// EpRet. Groups are compared over the epochs each has (their own common prefix). Each
/// metric gets Welch's test, the exact permutation and Mann-Whitney p-values, a
/// bootstrap interval and Holm's adjusted p over all the comparisons returned (the
/// family), and `differs` names what else than the algorithm tells the groups apart.
std::vector<Comparison> compare_with_base(const std::vector<CurveGroup>& groups,
                                          double confidence = 0.95);

}  // namespace mice::deep
