#include "finite_cmdp/model.hpp"

#include <cmath>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

std::string at(const std::string& where, const std::string& field) {
  return where.empty() ? field : where + ": " + field;
}

std::string sa_name(Index s, Index a) {
  return "(s=" + std::to_string(s) + ", a=" + std::to_string(a) + ")";
}

// Every entry of a table must be finite.
void check_finite_table(const RowMat& t, const std::string& where, const std::string& field) {
  for (Index s = 0; s < t.rows(); ++s)
    for (Index a = 0; a < t.cols(); ++a)
      if (!std::isfinite(t(s, a)))
        throw InputError(
            at(where, field + "[" + std::to_string(s) + "][" + std::to_string(a) + "]"),
            "value is not finite");
}

}  // namespace

void require_model_size(Index states, Index actions, const std::string& where) {
  if (states > kMaxPairs / actions)
    throw InputError(where, std::to_string(states) + " states x " + std::to_string(actions) +
                                " actions exceeds the limit of " + std::to_string(kMaxPairs) +
                                " state-action pairs");
}

void validate(const Cmdp& m, const std::string& where) {
  const Index S = m.num_states, A = m.num_actions;

  // Sizes.
  if (S <= 0) throw InputError(at(where, "states"), "must be positive, got " + std::to_string(S));
  if (A <= 0) throw InputError(at(where, "actions"), "must be positive, got " + std::to_string(A));
  if (m.P.rows() != S * A || m.P.cols() != S)
    throw InputError(at(where, "transitions"),
                     "matrix is " + std::to_string(m.P.rows()) + " x " +
                         std::to_string(m.P.cols()) + ", expected (states*actions) x states = " +
                         std::to_string(S * A) + " x " + std::to_string(S));
  if (m.R.rows() != S || m.R.cols() != A)
    throw InputError(at(where, "reward"),
                     "must be states x actions = " + std::to_string(S) + " x " + std::to_string(A));
  if (m.C.rows() != S || m.C.cols() != A)
    throw InputError(at(where, "cost"),
                     "must be states x actions = " + std::to_string(S) + " x " + std::to_string(A));
  if (m.rho.size() != S)
    throw InputError(at(where, "initial"), "has " + std::to_string(m.rho.size()) +
                                               " entries, expected " + std::to_string(S));
  if (!m.state_names.empty() && static_cast<Index>(m.state_names.size()) != S)
    throw InputError(at(where, "state_names"), "has " + std::to_string(m.state_names.size()) +
                                                   " entries, expected " + std::to_string(S));
  if (m.features.size() != 0 && m.features.rows() != S)
    throw InputError(at(where, "features"), "has " + std::to_string(m.features.rows()) +
                                                " rows, expected " + std::to_string(S));

  // Scalars.
  if (!(m.gamma >= 0.0 && m.gamma < 1.0))
    throw InputError(at(where, "gamma"), "must be in [0, 1), got " + fmt::format("{}", m.gamma));
  if (!std::isfinite(m.threshold)) throw InputError(at(where, "threshold"), "value is not finite");

  // Tables.
  check_finite_table(m.R, where, "reward");
  check_finite_table(m.C, where, "cost");
  if (m.features.size() != 0) check_finite_table(m.features, where, "features");

  // Transition rows: finite, non-negative, summing to 1.
  for (Index row = 0; row < S * A; ++row) {
    double sum = 0.0;
    for (SpMat::InnerIterator it(m.P, row); it; ++it) {
      const double p = it.value();
      if (!std::isfinite(p) || p < 0.0)
        throw InputError(at(where, "transitions " + sa_name(row / A, row % A) +
                                       " -> s'=" + std::to_string(it.col())),
                         "probability " + fmt::format("{}", p) + " is negative or not finite");
      sum += p;
    }
    if (std::abs(sum - 1.0) > kSimplexTolerance)
      throw InputError(at(where, "transitions " + sa_name(row / A, row % A)),
                       "probabilities sum to " + fmt::format("{}", sum) + ", expected 1");
  }

  // Initial distribution.
  double sum = 0.0;
  for (Index s = 0; s < S; ++s) {
    if (!std::isfinite(m.rho[s]) || m.rho[s] < 0.0)
      throw InputError(at(where, "initial[" + std::to_string(s) + "]"),
                       "probability " + fmt::format("{}", m.rho[s]) + " is negative or not finite");
    sum += m.rho[s];
  }
  if (std::abs(sum - 1.0) > kSimplexTolerance)
    throw InputError(at(where, "initial"),
                     "probabilities sum to " + fmt::format("{}", sum) + ", expected 1");
}

void validate_policy(const Cmdp& m, const Policy& pi, const std::string& where) {
  if (pi.rows() != m.num_states || pi.cols() != m.num_actions)
    throw InputError(where, "is " + std::to_string(pi.rows()) + " x " + std::to_string(pi.cols()) +
                                ", expected states x actions = " + std::to_string(m.num_states) +
                                " x " + std::to_string(m.num_actions));
  for (Index s = 0; s < pi.rows(); ++s) {
    double sum = 0.0;
    for (Index a = 0; a < pi.cols(); ++a) {
      const double p = pi(s, a);
      if (!std::isfinite(p) || p < 0.0)
        throw InputError(where + "[" + std::to_string(s) + "][" + std::to_string(a) + "]",
                         "probability " + fmt::format("{}", p) + " is negative or not finite");
      sum += p;
    }
    if (std::abs(sum - 1.0) > kSimplexTolerance)
      throw InputError(where + "[" + std::to_string(s) + "]",
                       "probabilities sum to " + fmt::format("{}", sum) + ", expected 1");
  }
}

Policy uniform_policy(const Cmdp& m) {
  return Policy::Constant(m.num_states, m.num_actions, 1.0 / static_cast<double>(m.num_actions));
}

Policy deterministic_policy(const Cmdp& m, const std::vector<Index>& actions) {
  Policy pi = Policy::Zero(m.num_states, m.num_actions);
  for (Index s = 0; s < m.num_states; ++s) pi(s, actions[s]) = 1.0;
  return pi;
}

}  // namespace mice::cmdp
