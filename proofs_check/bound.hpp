// The worst-case constraint violation of one policy update, exactly: J_C(pi_k),
// J_C(pi_{k+1}), the KL and TV terms, every epsilon, and each form of the bounds of
// Theorem 2 (paper eq. 15, eq. 58, the form its proof supports) and of CPO (Achiam et al.
// 2017, Corollary 2 and Proposition 1; paper eq. 70), with the term that dominates each.
// For a user's own model and update: `mice bound`, or check_update() in a test.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "finite_cmdp/model.hpp"
#include "finite_cmdp/trust_region.hpp"
#include "lib/json_io.hpp"

namespace mice::proofs {

/// One additive term of a bound (e.g. "trust region" = sqrt(2 delta) gamma eps_C / (1-gamma)^2).
struct BoundTerm {
  std::string name;
  double value = 0.0;
};

/// One form of the bound J_C(pi_{k+1}) <= value.
struct BoundForm {
  std::string name;       ///< "eq15", "eq58", "proof_supported", "cpo_tv", "cpo_kl", "cpo_bound"
  std::string source;     ///< where it is stated, e.g. "paper eq. 15 (Theorem 2)"
  std::string statement;  ///< the right side in plain text
  /// Whether the form is a theorem for this update: the ones without "expected" may fail
  /// (they are the printed statements the project found wrong, docs/theory.md).
  bool expected_to_hold = false;
  /// Whether its premise holds for this update (the d- and delta-forms need pi_{k+1} in
  /// problem 9's feasible set; the a-priori forms always apply).
  bool applies = true;
  std::string premise;  ///< the premise in words ("" when none)
  std::vector<BoundTerm>
      terms;             ///< value = sum of the terms; terms[0] is the base (d or J_C(pi_k))
  double value = 0.0;    ///< the bound
  double slack = 0.0;    ///< value - J_C(pi_{k+1})
  bool holds = true;     ///< slack >= -tolerance
  std::string dominant;  ///< the largest correction term (terms[1..]) by magnitude
};

/// Everything about one update pi_k -> pi_{k+1}.
struct UpdateBound {
  double gamma = 0.0, threshold = 0.0, delta = 0.0;
  double J_R_k = 0.0, J_R_next = 0.0;  ///< J_R(pi_k), J_R(pi_{k+1})
  double J_C_k = 0.0, J_C_next = 0.0;  ///< J_C(pi_k), J_C(pi_{k+1}) (the true values)
  double kl_mean = 0.0;  ///< E_{s~d^{pi_k}} KL(pi_{k+1} || pi_k)[s] (problem 9's trust region)
  double kl_max = 0.0;   ///< max_s KL(pi_{k+1} || pi_k)[s]
  double tv_mean = 0.0;  ///< E_{s~d^{pi_k}} D_TV(pi_{k+1} || pi_k)[s]
  double tv_max = 0.0;   ///< max_s D_TV
  double eps_C_k = 0.0;  ///< max_s |E_{a~pi_{k+1}} A_C^{pi_k}(s, a)| (CPO's, eq. 59)
  double eps_C_next =
      0.0;  ///< max_s |E_{a~pi_{k+1}} A_C^{pi_{k+1}}(s, a)| (eq. 58's; 0 up to rounding)
  double eps_EI = 0.0;  ///< max_s |E_{a~pi_{k+1}} A^EI(s, a | pi_k)| (eq. 14)
  /// CPO's linearized constraint J_C(pi_k) + 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[A_C^{pi_k}].
  double linearized_cpo = 0.0;
  /// Problem 9's: J_C(pi_k) + 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[A^EI(. | pi_k)] (eq. 9).
  double linearized_mice = 0.0;
  double I_trajectory = 0.0;     ///< I = E_{tau|pi_{k+1}}[sum_t g^t c^I] (eq. 15 / 58)
  double I_proof = 0.0;          ///< 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[c^I] (what eq. 61 bounds)
  bool in_trust_region = false;  ///< kl_mean <= delta
  bool feasible_cpo = false;     ///< in the trust region and linearized_cpo <= d
  bool feasible_mice = false;    ///< in the trust region and linearized_mice <= d (problem 9)
  double tolerance = 0.0;        ///< of the comparisons (solve residuals and rounding)
  /// of the forms about an update of problem 9: tolerance + the solver's feasibility
  /// tolerance (proofs_check/exact.hpp update_tolerance, as `mice prove`)
  double update_tolerance = 0.0;
  double residual = 0.0;         ///< worst relative residual of the linear solves
  std::vector<BoundForm> forms;  ///< in the order of docs/theory.md "Checking your own update"

  /// True when no form that is expected to hold and applies is exceeded.
  bool holds() const;
  /// The forms that are expected to hold, apply, and are exceeded.
  std::vector<const BoundForm*> failures() const;
};

/// Evaluates the update pi_k -> pi_next on `model` (its threshold is d) with the
/// intrinsic cost table `intrinsic` (S x A, >= 0; all zeros for a CPO update) and the
/// trust-region size `delta`, exactly (direct or Krylov solves, residual-checked).
/// Throws InputError on policies or a table of the wrong shape, a policy row that is not
/// a probability distribution, a negative or non-finite c^I, or delta not in (0, inf).
UpdateBound check_update(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                         const cmdp::Policy& pi_next, const RowMat& intrinsic, double delta);

/// The report as JSON (every quantity, every form with its terms).
Json to_json(const UpdateBound& b);

/// The exact CPO step from pi_k (finite_cmdp/learning/cpo.hpp with the exact occupancy and
/// advantages of pi_k, no exploration floor): MICE-CPO's for `intrinsic`, CPO's for a zero
/// table; CPO's recovery step (least linearized cost in the trust region) when problem 9
/// has no feasible point. `case_name`, when given, receives which case it was; `fallback`
/// whether the solver's answer was uncertified and the step is the best of both solvers
/// and pi_k (finite_cmdp/learning/cpo.hpp CpoStep::fallback).
cmdp::Policy cpo_update(const cmdp::Cmdp& model, const cmdp::Policy& pi_k, const RowMat& intrinsic,
                        double delta, std::string* case_name = nullptr, bool* fallback = nullptr);

/// The certificate of `pi_next` as an answer of problem 9 from pi_k (exact occupancy and
/// advantages of pi_k, c^I = `intrinsic`): duality gap and KKT residual
/// (finite_cmdp/trust_region.hpp certify_trust_region).
cmdp::TrustRegionCertificate problem9_certificate(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                                                  const cmdp::Policy& pi_next,
                                                  const RowMat& intrinsic, double delta);

/// A c^I table from the MICE cost model (paper eq. 3-4, the tabular cost model of
/// finite_cmdp/learning/episode_intrinsic.hpp, paper variant): `episodes` episodes of pi_k
/// sampled with `seed`, their unsafe ones stored in the memory, c^I of every step from
/// eq. 3 with k = 0, then the mean c^I per visited (s, a) (0 where none was visited), as
/// the MICE-CPO step of `mice cmdp train` estimates it. Throws InputError on bad keys.
RowMat sampled_intrinsic(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                         const std::vector<std::string>& cost_keys, Index episodes,
                         std::uint64_t seed);

/// Reads a c^I table for `model`: a JSON object {"intrinsic": [[...], ...]} with S rows of
/// A numbers >= 0. Throws InputError naming the file, row and column.
RowMat load_intrinsic(const cmdp::Cmdp& model, const std::string& path);

}  // namespace mice::proofs
