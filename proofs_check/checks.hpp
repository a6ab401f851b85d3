// The paper's statements as checks: one interface (instance in, both sides and the
// slack out) and a registry of them (docs/theory.md).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "lib/params.hpp"
#include "proofs_check/exact.hpp"
#include "proofs_check/instance.hpp"

namespace mice::proofs {

/// What a statement asserts.
enum class Kind { Identity, Inequality, Convergence };
/// Names of Kind's values (lib/params.hpp).
constexpr std::array<EnumName<Kind>, 3> enum_names(Kind) {
  return {{
      {Kind::Identity, "identity"},
      {Kind::Inequality, "inequality"},
      {Kind::Convergence, "convergence"},
  }};
}

/// One form of a statement: as printed in the paper, or what its printed proof supports.
struct Variant {
  std::string name;       ///< e.g. "printed", "cpo_supported"
  std::string statement;  ///< the formula in plain text
  bool expected_to_hold;  ///< whether the project expects zero failures (exit 1 otherwise)
};

/// How problem 9 was solved for an outcome of theorem2 or cpo_bound.
enum class Problem9 {
  kNotUsed,       ///< the check does not solve problem 9
  kCertified,     ///< solved, duality gap <= kCertifiedGap
  kUncertified,   ///< a feasible answer whose gap stayed above kCertifiedGap
  kInfeasible,    ///< no feasible point, certified by the dual lower bound on the cost
  kSolverFailed,  ///< no feasible answer found, infeasibility not certified
};

/// The duality gap under which a problem-9 answer counts as solved to optimality.
inline constexpr double kCertifiedGap = 1e-8;

/// Both sides of one variant on one instance. For an inequality lhs <= rhs the slack
/// is rhs - lhs; for an identity it is tolerance - |lhs - rhs|. Holds iff slack >= 0
/// (inequalities also get the tolerance: slack >= -tolerance counts as holding).
struct Outcome {
  double lhs = 0.0;        ///< left side
  double rhs = 0.0;        ///< right side
  double slack = 0.0;      ///< see above
  double tolerance = 0.0;  ///< numerical tolerance tied to the solve residual
  double residual = 0.0;   ///< worst residual of the solves behind it
  bool holds = true;       ///< the verdict
  bool applicable = true;  ///< false: the statement says nothing here (e.g. problem 9 infeasible)
  Problem9 problem9 = Problem9::kNotUsed;  ///< theorem2, cpo_bound: how problem 9 was solved
  double gap = 0.0;       ///< theorem2, cpo_bound: the duality gap of problem 9's answer
  bool fallback = false;  ///< theorem2, cpo_bound: the multi-start SLSQP fallback ran
};

/// A check: its variants and a function computing one Outcome per variant.
struct Check {
  std::string name;               ///< registry name, e.g. "lemma1"
  std::string equation;           ///< paper numbering, e.g. "eq. 7 / 37"
  Kind kind = Kind::Identity;     ///< identity, inequality or convergence
  bool available = true;          ///< false: listed, skipped, reported as not yet available
  std::string note;               ///< why it is unavailable, or a remark
  std::vector<Variant> variants;  ///< printed form first
  /// One Outcome per variant, in the order of `variants`.
  std::vector<Outcome> (*run)(const Instance&, const Exact&) = nullptr;
};

/// Problem 9's maximizer from x.pi (the exact SLSQP solve theorem2 and cpo_bound start
/// from), or nothing when the solve found no feasible point.
std::optional<cmdp::Policy> problem9_maximizer(const Instance& x);

/// The updates pi_{k+1} that theorem2 and cpo_bound bound on `x`: problem 9's best
/// feasible answer, its midpoint with pi_k, pi_k and pi' (each where it is feasible).
std::vector<cmdp::Policy> problem9_candidates(const Instance& x);

/// One form of the bound J_C(pi_{k+1}) <= d - I + coef eps_C / (1-g)^2 (theorem2, cpo_bound).
struct Problem9Form {
  bool coef_main_text;  ///< sqrt(2 delta g) (eq. 15 / 58) instead of sqrt(2 delta) g (eq. 64 / 70)
  bool eps_k;           ///< eps_C with A_C^{pi_k} instead of A_C^{pi_{k+1}}
  int intrinsic;  ///< 0: no I (CPO, eq. 70); 1: I over pi_{k+1}'s trajectories; 2: eq. 61's term
};

/// The form of variant `variant` of theorem2 or cpo_bound; throws InputError for another check.
Problem9Form problem9_form(const Check& check, std::size_t variant);

/// Whether `check` tests updates of problem 9 (theorem2, cpo_bound).
bool uses_problem9(const Check& check);

/// Whether theorem3 runs on `x` (every tenth instance of a stream, gamma <= 0.95).
bool theorem3_runs_on(const Instance& x);

/// The error curves of theorem3's learning run on `x` (the check's settings and seed).
struct Theorem3Curves {
  std::vector<Index> t;          ///< updates at the log-spaced samples
  std::vector<double> decaying;  ///< ||Q_t - Q*_C||_inf with c^I = h gamma_I^k g
  std::vector<double> control;   ///< ||Q_t - Q*_C||_inf of the gamma_I = 1 control
  double rate = 0.0;             ///< fitted slope of log error against log t (decaying run)
};

/// Runs theorem3's learning run on `x` and returns its error curves.
Theorem3Curves theorem3_curves(const Instance& x);

/// The fixed point of eq. 66's operator as printed, T Q(s, a) = c^E(s, a) + g min_a'
/// sum_s' P(s'|s, a) Q(s', a') (one a' for all successors; c^I has decayed to 0), by value
/// iteration (T is a g-contraction: |min x - min y| <= max |x - y|) until the error bound
/// g/(1-g) ||Q_{n+1} - Q_n|| is below `tol`. Returns the bound reached in `bound`.
RowMat literal_eq66_fixed_point(const cmdp::Cmdp& m, double tol, double& bound);

/// All nine checks of docs/theory.md, in its order.
const std::vector<Check>& registry();

/// The check named `name`; throws InputError listing the known names otherwise.
const Check& find_check(const std::string& name);

/// Parses a comma-separated list of check names ("all" or empty: every check), in
/// registry order without repeats.
std::vector<const Check*> parse_check_list(const std::string& list);

}  // namespace mice::proofs
