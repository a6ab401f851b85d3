// Running checks over many instances: per-variant counts, failures and tightest cases.
#pragma once

#include <iosfwd>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "proofs_check/checks.hpp"

namespace mice::proofs {

/// What a suite run covers.
struct SuiteOptions {
  std::vector<const Check*> checks = {};  ///< empty: every check of the registry
  Index instances = 200;                  ///< random instances (docs/theory.md uses >= 1000)
  Index builtin_instances = 20;           ///< instances on the teaching gridworld and chain
  std::uint64_t seed = 1;                 ///< seed of the random and built-in streams
  RandomInstanceParams random = {};       ///< ranges of the random instances
  int threads = 0;                        ///< OpenMP threads (0: OpenMP's default); any
                                          ///< number gives the same result
};

/// The result of one variant of one check over all instances.
struct VariantSummary {
  const Check* check = nullptr;           ///< the check
  std::size_t variant = 0;                ///< index into check->variants
  Index instances = 0;                    ///< instances evaluated (0 when unavailable)
  Index failures = 0;                     ///< instances where it did not hold
  Index skipped = 0;                      ///< instances where it was not applicable
  double min_slack = 0.0;                 ///< smallest slack seen
  double max_residual = 0.0;              ///< worst solve residual behind it
  std::string min_id;                     ///< the instance with the smallest slack
  std::optional<Instance> tightest;       ///< that instance
  std::optional<Instance> first_failure;  ///< the first failing instance
  std::vector<double> slacks;             ///< every applicable slack, in order (histograms)
  /// theorem2, cpo_bound: how problem 9 was solved over the instances (kCertified:
  /// duality gap <= kCertifiedGap; kInfeasible: certified by the dual lower bound).
  Index problem9_certified = 0, problem9_uncertified = 0, problem9_infeasible = 0,
        problem9_solver_failed = 0;
  Index problem9_fallbacks = 0;   ///< solves that needed the multi-start SLSQP fallback
  double problem9_max_gap = 0.0;  ///< largest duality gap of a solved instance
  /// The variant's name, statement and expectation.
  const Variant& info() const { return check->variants[variant]; }
};

/// Folds one outcome of (check, variant) on `x` into its summary.
void record(VariantSummary& s, const Outcome& o, const Instance& x);

/// Folds `from` into `into` as if from's instances had been recorded after into's (the
/// earlier tightest instance and first failure win ties), so merging in a fixed order
/// gives the same summary however the work was split.
void merge(VariantSummary& into, const VariantSummary& from);

/// One line per check that solves problem 9 (theorem2, cpo_bound): solves certified
/// optimal, uncertified, infeasible (certified), solver failures, fallbacks, largest gap.
void print_problem9(const std::vector<VariantSummary>& summaries, std::ostream& out);

/// Runs every check in `options` on the random and built-in instances. Summaries
/// come in registry order, one per variant; unavailable checks get instances = 0.
std::vector<VariantSummary> run_suite(const SuiteOptions& options);

/// Prints the summary table: check, variant, expected, instances, skipped (statement
/// not applicable), failures, smallest slack and the instance that gave it.
void print_table(const std::vector<VariantSummary>& summaries, std::ostream& out);

/// The same table with the adversarial search (`searched` from run_search over the same
/// checks): the searched instances and their failures in two more columns, the smallest
/// slack and its instance over both. Checks left out of the search show "-".
void print_table(const std::vector<VariantSummary>& summaries,
                 const std::vector<VariantSummary>& searched, std::ostream& out);

/// Runs every variant of `check` on one instance (throws InputError for an unavailable check).
std::vector<Outcome> run_check(const Check& check, const Instance& x);

/// One replayed instance file: the check and variant it names, the new outcome and
/// the verdict recorded in the file.
struct Replay {
  Instance instance;             ///< the instance read back
  const Check* check = nullptr;  ///< the check named in the file
  std::size_t variant = 0;       ///< the variant named in the file
  Outcome outcome;               ///< the outcome computed now
  bool recorded_holds = true;    ///< the verdict stored in the file ("holds" or "fails")
  double recorded_slack = 0.0;   ///< the slack stored in the file
  double recorded_lhs = 0.0;     ///< both sides stored in the file
  double recorded_rhs = 0.0;
  /// The verdict of the certificate stored in the file ("certified fails", ...; empty:
  /// none stored).
  std::string recorded_certificate;
  /// How far the replayed slack may be from the recorded one: the larger of the two
  /// comparison tolerances and 1e-9 max(1, |recorded slack|) (rounding of the learning
  /// runs of lemma2 and theorem3).
  double value_tolerance = 0.0;
  /// True when the replay reaches the recorded verdict.
  bool same_verdict() const { return outcome.holds == recorded_holds; }
  /// True when the replayed slack is within value_tolerance of the recorded one, and each
  /// side within value_tolerance times max(1, |recorded side|).
  bool same_value() const;
};

/// Saves `x` as a replayable instance of (check, variant) with its verdict in `dir`
/// under `name` (save_instance); returns the descriptor path. With `certify`, the
/// certificate of the case (proofs_check/certify.hpp) is stored in it as "certificate"
/// when the variant has one.
std::string save_case(const Instance& x, const Check& check, std::size_t variant,
                      const Outcome& outcome, const std::string& dir, const std::string& name,
                      bool certify = false);

/// Reads and re-runs an instance file written by save_case; throws InputError for a
/// missing, corrupt or unknown-check file.
Replay replay(const std::string& path);

/// Writes a replayed case back in the current format (e.g. adding problem 9's
/// maximizer to a case saved before it was stored) under the same name; returns the
/// descriptor path.
std::string rewrite_case(const Replay& r, const std::string& path);

/// True when a variant expected to hold failed somewhere (the command's exit status 1).
bool expected_failure(const std::vector<VariantSummary>& summaries);

}  // namespace mice::proofs
