// Helpers for the network tests: central finite differences, random data and the
// error measure used by every gradient check.
#pragma once

#include <functional>

#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::nn::test {

/// Central-difference gradient of f at x with step h (error O(h^2)).
inline Vec numeric_gradient(const std::function<double(const Vec&)>& f, const Vec& x,
                            double h = 1e-5) {
  Vec g(x.size());
  Vec xp = x;
  for (Index i = 0; i < x.size(); ++i) {
    xp[i] = x[i] + h;
    const double up = f(xp);
    xp[i] = x[i] - h;
    const double down = f(xp);
    xp[i] = x[i];
    g[i] = (up - down) / (2.0 * h);
  }
  return g;
}

/// max_i |a_i - b_i| / max(1, max_i |b_i|): the relative error every check bounds.
inline double rel_error(const Eigen::Ref<const Vec>& a, const Eigen::Ref<const Vec>& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

/// A rows x cols matrix of independent N(0, scale^2) draws.
inline RowMat random_matrix(Index rows, Index cols, Rng& rng, double scale = 1.0) {
  RowMat m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng, 0.0, scale);
  return m;
}

/// A vector of independent N(0, scale^2) draws.
inline Vec random_vector(Index n, Rng& rng, double scale = 1.0) {
  Vec v(n);
  for (Index i = 0; i < n; ++i) v[i] = normal(rng, 0.0, scale);
  return v;
}

/// Flattens a row-major matrix into a vector (row by row).
inline Vec flat(const Eigen::Ref<const RowMat>& m) {
  return Eigen::Map<const Vec>(m.data(), m.size());
}

/// Counts heap allocations (malloc, calloc, realloc, aligned variants, hence also
/// operator new) made by any thread between start() and stop(). See alloc_count.cpp.
struct AllocationCounter {
  static void start();
  static long stop();
};

}  // namespace mice::nn::test
