// The adversarial search: NLopt (derivative-free SBPLX, random restarts) minimizing one
// variant's slack over the parameters of a small instance (docs/theory.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proofs_check/suite.hpp"

namespace mice::proofs {

/// Why `check` is left out of the search, or empty when it is searched.
std::string search_exclusion(const Check& check);

/// Size of a searched instance: S states, A actions and the time step t of eq. 72
/// (fixed during one local run; the continuous parameters are searched).
struct SearchShape {
  Index states = 2;   ///< S
  Index actions = 2;  ///< A
  Index horizon = 5;  ///< t of eq. 72
};

/// Number of parameters of an instance of `shape`: logits of P (S A S), of rho (S), R, c^E,
/// logits of pi and pi', fractions of c^I (S A each), gamma, h, delta and xi (4).
Index search_dimension(const SearchShape& shape);

/// Box of every searched parameter.
struct SearchBox {
  double logit = 8.0;        ///< logits in [-logit, logit]: probabilities down to ~e^-16
  double min_gamma = 0.5;    ///< gamma range, as the random instances
  double max_gamma = 0.99;   ///< (RandomInstanceParams)
  double min_h = 0.01;       ///< h range (paper C.2.1 uses 0.6)
  double max_h = 1.0;        ///< as RandomInstanceParams::max_h
  double min_delta = 1e-4;   ///< delta range
  double max_delta = 0.1;    ///< as RandomInstanceParams::max_delta
  double min_reward = -1.0;  ///< R in [min_reward, 1]
};

/// Lower and upper bounds of the parameters of `shape`, in the order of search_dimension.
void search_bounds(const SearchShape& shape, const SearchBox& box, std::vector<double>& lower,
                   std::vector<double>& upper);

/// The instance with parameters `theta` (inside search_bounds): rows of P, rho, pi and pi'
/// are softmaxes of their logits, c^I = fraction h/2, and the threshold is
/// L(pi) + xi sqrt(delta) max|A^EI| / (2 (1-gamma)) as in draw_threshold.
Instance decode_instance(const SearchShape& shape, const std::vector<double>& theta,
                         const std::string& id);

/// What the search covers and how long it runs.
struct SearchOptions {
  std::vector<const Check*> checks = {};  ///< empty: every check of the registry
  /// Wall-clock budget of the whole search in seconds, split evenly over the searched
  /// variants (0: no time limit; then max_evaluations must be set).
  double seconds = 0.0;
  /// Evaluations per searched variant (0: no limit; then seconds must be set). An
  /// evaluation budget makes the search deterministic (the tests use it).
  Index max_evaluations = 0;
  /// Evaluations of one local SBPLX run before a restart. 600 is this module's choice:
  /// several passes of the simplex over up to 132 parameters, and still dozens of
  /// restarts (fresh shapes and starting points) per variant in a 60 s search.
  Index restart_evaluations = 600;
  std::uint64_t seed = 1;  ///< seed of the restarts (shapes, t and starting points)
  Index min_states = 2;    ///< smallest S (small instances: the issue asks for 2-4 states)
  Index max_states = 4;    ///< largest S
  Index min_actions = 2;   ///< smallest A (issue: 2-3 actions)
  Index max_actions = 3;   ///< largest A
  SearchBox box = {};      ///< parameter ranges
  int threads = 0;         ///< OpenMP threads (0: OpenMP's default)
};

/// Runs the search for every variant of every searchable check in `options`: each
/// variant is the target of its own restarts (minimizing its slack, for identities its
/// slack / tolerance = 1 - |lhs - rhs| / tolerance), and every evaluated instance is recorded
/// for every variant of its check. Summaries come in registry order, one per variant
/// (excluded and unavailable checks get instances = 0). Instances are named
/// "search:SEED:CHECK/VARIANT:RESTART". The variants run in parallel (OpenMP); with an
/// evaluation budget the result does not depend on the number of threads.
std::vector<VariantSummary> run_search(const SearchOptions& options);

}  // namespace mice::proofs
