// Certificates: a check's verdict on one instance decided in exact arithmetic. The
// instance's doubles are read as the rationals they denote (the rows of P, rho and the
// policies divided by their exact sums, so that they are distributions exactly); every
// linear quantity (values, occupancies, advantages, the J's, I, eps) is an exact rational;
// sqrt and log are enclosed by MPFR's outward rounding; the verdict is the sign of the
// slack's enclosure (docs/theory.md "Certificates").
#pragma once

#include <array>
#include <string>

#include "lib/json_io.hpp"
#include "lib/params.hpp"
#include "proofs_check/checks.hpp"
#include "proofs_check/rational.hpp"

namespace mice::proofs {

/// The verdict of a certificate.
enum class Certified {
  kFails,          ///< the slack's enclosure lies below 0 (for theorem2 and cpo_bound: for
                   ///< an update whose membership in problem 9's feasible set is certified)
  kHolds,          ///< the slack's enclosure lies at or above 0
  kUndecided,      ///< the enclosure contains 0, or a premise could not be decided
  kNotApplicable,  ///< the statement says nothing here (no update of problem 9 to bound)
};
/// Names of Certified's values (lib/params.hpp).
constexpr std::array<EnumName<Certified>, 4> enum_names(Certified) {
  return {{
      {Certified::kFails, "certified fails"},
      {Certified::kHolds, "certified holds"},
      {Certified::kUndecided, "undecided"},
      {Certified::kNotApplicable, "not applicable"},
  }};
}

/// One variant of one check on one instance, decided exactly.
struct Certificate {
  Certified verdict = Certified::kUndecided;
  /// Encloses the exact slack: rhs - lhs for an inequality, -|lhs - rhs| for an identity
  /// (so an identity holds exactly when the slack is 0).
  Enclosure slack;
  /// The double check's own slack recomputed exactly: for theorem2 and cpo_bound the
  /// smallest slack over the updates the double check bounds, as they are (some may meet
  /// problem 9's constraints only up to rounding; `slack` is of updates certified to meet
  /// them); for every other check the same as `slack`.
  Enclosure recomputed;
  /// What the slack belongs to (for problem 9's bounds, which pi_{k+1}) or why undecided.
  std::string note;
  /// The largest change made by putting the rows of P, rho and the policies on the
  /// simplex exactly (the certificate is for that CMDP).
  double row_change = 0.0;
};

/// Whether variant `variant` of `check` has a certificate; otherwise `why` says why (the
/// learning runs of lemma2 and of theorem3's sampled and control_ei variants are
/// stochastic statistics, not exact quantities).
bool certifiable(const Check& check, std::size_t variant, std::string* why = nullptr);

/// Certifies variant `variant` of `check` on `x`; throws InputError when it is not
/// certifiable.
Certificate certify(const Instance& x, const Check& check, std::size_t variant);

/// The certificate as JSON: verdict, slack_lo / slack_hi (doubles rounded outward),
/// slack_width, the exact endpoints as "p/q" strings when short, note and row_change.
Json to_json(const Certificate& c);

}  // namespace mice::proofs
