// Shared fixtures for the finite-CMDP tests: small models and independent dense solves.
#pragma once

#include <Eigen/LU>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "lib/rng.hpp"

namespace mice::cmdp::testing {

/// A small random model (Garnet) with a fixed seed.
inline Cmdp small_garnet(std::uint64_t seed, Index S = 12, Index A = 3, Index b = 4,
                         double gamma = 0.9) {
  GarnetParams p;
  p.states = S;
  p.actions = A;
  p.branching = b;
  p.gamma = gamma;
  p.seed = seed;
  return garnet(p);
}

/// A random policy with full support, rows on the simplex.
inline Policy random_policy(const Cmdp& m, std::uint64_t seed) {
  Rng rng(seed);
  Policy pi(m.num_states, m.num_actions);
  for (Index s = 0; s < m.num_states; ++s) {
    for (Index a = 0; a < m.num_actions; ++a) pi(s, a) = uniform(rng, 0.05, 1.0);
    pi.row(s) /= pi.row(s).sum();
  }
  return pi;
}

/// Dense P_pi assembled independently from the sparse model (no shared code path).
inline Mat dense_P_pi(const Cmdp& m, const Policy& pi) {
  const Mat P = Mat(m.P);
  Mat Ppi = Mat::Zero(m.num_states, m.num_states);
  for (Index s = 0; s < m.num_states; ++s)
    for (Index a = 0; a < m.num_actions; ++a) Ppi.row(s) += pi(s, a) * P.row(s * m.num_actions + a);
  return Ppi;
}

/// V^pi for the stage table by a dense LU solve.
inline Vec dense_values(const Cmdp& m, const Policy& pi, const RowMat& stage) {
  const Mat M = Mat::Identity(m.num_states, m.num_states) - m.gamma * dense_P_pi(m, pi);
  const Vec r = pi.cwiseProduct(stage).rowwise().sum();
  return M.partialPivLu().solve(r);
}

}  // namespace mice::cmdp::testing
