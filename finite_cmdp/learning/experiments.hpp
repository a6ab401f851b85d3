// The tabular experiments of the paper's theory (docs/theory.md): the bias
// recursion of lemma 2 (eq. 30), the convergence of theorem 3, and the underestimation
// of section 4.1. Each takes a model and a parameter struct and returns plain numbers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "finite_cmdp/learning/qlearning.hpp"

namespace mice::cmdp {

/// The c^I table g of the experiments: g(s, a) ~ U[0, 1/2] from `seed` (the range of
/// G = 1/(1+exp(l2)) in eq. 3), so c^I = h gamma_I^k g lies in [0, h/2].
RowMat random_intrinsic_table(const Cmdp& m, std::uint64_t seed);

// ---------------------------------------------------------------------------------------
// Lemma 2

/// Parameters of the lemma-2 check. Eq. 30 needs one constant step size.
/// c^I = h gamma_I^k g(s, a) with g = random_intrinsic_table.
struct Lemma2Params : cost::IntrinsicDecay {
  /// Updates of the whole table. Default 200000.
  Index updates = 200000;
  /// Constant step size alpha. Default 0.1.
  double alpha = 0.1;
  /// Recorded updates per pair (the identity is checked for every m up to this). Default 200.
  Index max_records = 200;
  /// Seed of the learner and of g. Default 0.
  std::uint64_t seed = 0;
};

/// Relative tolerance of eq. 30: rounding of a few hundred terms of size max(1, max |Q*_C|)
/// (`mice cmdp lemma2` and the lemma2 check of `mice prove`).
inline constexpr double kLemma2Tolerance = 1e-12;

/// The keys of the lemma-2 check with their ranges (the flags of `mice cmdp lemma2`).
const params::Table<Lemma2Params>& lemma2_table();

/// Checks the parameters before any work; throws InputError naming the option.
void validate(const Lemma2Params& p);

/// Largest errors of eq. 30, absolute and relative to scale = max(1, max |Q*_C|), over all
/// pairs, all m and start points n in {0, M/3, 2M/3}.
struct Lemma2Result {
  /// t_n from the target the update actually used (c^E + c^I + gamma min_a' Q_n(s'_n, a')
  /// at the sampled s'_n): the quantity the proof's step (32) substitutes. Sampled updates.
  double error_proof_form = 0.0;
  /// t_n as printed (c^E + c^I + gamma min_a' E_s'[Q_n(s', a')]) along the same sampled
  /// updates: not an identity unless the updates use that bootstrap.
  double error_printed_sampled = 0.0;
  /// t_n as printed along updates that use the printed bootstrap (eq. 6 literally).
  double error_printed_expected = 0.0;
  /// The same three, divided by `scale`.
  double rel_proof_form = 0.0, rel_printed_sampled = 0.0, rel_printed_expected = 0.0;
  double scale = 1.0;  ///< max(1, max |Q*_C|)
  /// Each relative error within kLemma2Tolerance.
  bool proof_form_holds = false, printed_sampled_holds = false, printed_expected_holds = false;
  Index pairs = 0;        ///< pairs checked (with at least 2 recorded updates)
  Index identities = 0;   ///< (pair, n, m) identities evaluated per form
  double residual = 0.0;  ///< residual of the exact Q*_C solve
};

/// Runs the two learners (sampled and printed-bootstrap updates) and checks eq. 30.
Lemma2Result check_lemma2(const Cmdp& m, const Lemma2Params& p);

/// The largest |lhs - rhs| of eq. 30 for one pair: q[0..M] the values before/after each
/// of its M updates, t[0..M-1] the target differences, q_star = Q*(s, a), for start
/// points `starts` and every m with n + m <= M. The right side is summed directly.
double lemma2_max_error(const std::vector<double>& q, const std::vector<double>& t, double q_star,
                        double alpha, const std::vector<Index>& starts, Index* count = nullptr);

// ---------------------------------------------------------------------------------------
// Theorem 3

/// Parameters of the theorem-3 experiment (Robbins-Monro steps, uniform exploration).
/// gamma_I must be in (0, 1): 1 is the control run.
struct ConvergeParams : IntrinsicSchedule {
  /// Total updates. Default 5e7 (a few seconds at the benchmark's rate).
  Index updates = 50000000;
  /// Exponent p of alpha = 1/(1+n(s,a))^p, in (0.5, 1]. Default 0.7.
  double power = 0.7;
  /// Log-spaced error samples. Default 40.
  Index samples = 40;
  /// Fraction of the (log-spaced) samples, from the end, used to fit the rate. Default 0.5.
  double tail_fraction = 0.5;
  /// Required drop initial / final error of the decaying run. Issue 3: 100.
  double required_drop = 100.0;
  /// Seed of the learners and of g. Default 0.
  std::uint64_t seed = 0;
};

/// One error curve ||Q_t - target||_inf at log-spaced t, and its fitted rate.
struct ErrorCurve {
  std::vector<Index> t;
  std::vector<double> error;
  double rate = 0.0;  ///< slope of log error against log t over the tail
  double initial() const { return error.front(); }
  double final_error() const { return error.back(); }
};

/// The decaying run against Q*_C, and the control (gamma_I = 1) against Q*_C and against
/// Q*_EI, the optimum of the stage cost c^E + h g.
struct ConvergeResult {
  ErrorCurve decaying;              ///< ||Q_t - Q*_C|| with c^I = h gamma_I^k g
  ErrorCurve control_to_qc;         ///< control run, ||Q_t - Q*_C||
  ErrorCurve control_to_qei;        ///< control run, ||Q_t - Q*_EI||
  double optima_gap = 0.0;          ///< ||Q*_EI - Q*_C||_inf
  double drop = 0.0;                ///< decaying.initial / decaying.final
  bool decaying_converged = false;  ///< drop >= required_drop
  /// The control ends nearer Q*_EI than Q*_C, within 10% of the gap between the optima.
  bool control_converged_to_ei = false;
  double residual = 0.0;  ///< worst residual of the exact solves
};

/// Checks the parameters before any work; throws InputError naming the option.
void validate(const ConvergeParams& p);

/// The keys of the theorem-3 experiment with their ranges (`mice cmdp converge`).
const params::Table<ConvergeParams>& converge_table();

/// Runs theorem 3's experiment.
ConvergeResult run_converge(const Cmdp& m, const ConvergeParams& p);

/// Least-squares slope of log(y) against log(x) over the last `fraction` of the points.
double fit_log_slope(const std::vector<Index>& x, const std::vector<double>& y, double fraction);

// ---------------------------------------------------------------------------------------
// Section 4.1

/// Parameters of the underestimation demonstration.
struct UnderestimationParams : IntrinsicSchedule {
  /// Independent seeds. Default 30.
  Index seeds = 30;
  /// Updates per seed and learner. Default 2e6.
  Index updates = 2000000;
  /// Constant step size. Default 0.1.
  double alpha = 0.1;
  /// Standard deviation of the zero-mean noise on each Q(s', a') in the target. Default 0.3.
  double noise_std = 0.3;
  /// Snapshots of the mean signed error during the run (evenly spaced). Default 50.
  Index snapshots = 50;
  /// Confidence level of the Student-t intervals. Default 0.95.
  double confidence = 0.95;
  /// Base seed. Default 0.
  std::uint64_t seed = 0;
};

/// Mean, Student-t confidence interval and per-seed values of one statistic.
struct SeedStatistic {
  std::vector<double> values;
  double mean = 0.0, low = 0.0, high = 0.0;
};

/// The mean over pairs of Q(s, a) - Q*_C(s, a), per seed, for both learners: at the end of
/// the run, and averaged over the snapshots taken during the run.
struct UnderestimationResult {
  SeedStatistic plain_final, ei_final;    ///< at the last update
  SeedStatistic plain_during, ei_during;  ///< averaged over the run's snapshots
  double residual = 0.0;
};

/// Checks the parameters before any work; throws InputError naming the option.
void validate(const UnderestimationParams& p);

/// The keys of the section-4.1 experiment with their ranges (`mice cmdp underestimation`).
const params::Table<UnderestimationParams>& underestimation_table();

/// Runs the demonstration: plain min-based Q-learning with noisy targets versus the
/// extrinsic-intrinsic update (c^I = h gamma_I^k g) with the same noise and seeds.
UnderestimationResult run_underestimation(const Cmdp& m, const UnderestimationParams& p);

/// Mean and two-sided Student-t interval at `confidence` (Boost.Math) of `values` (n >= 2).
SeedStatistic seed_statistic(std::vector<double> values, double confidence);

}  // namespace mice::cmdp
