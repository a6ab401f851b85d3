#include "finite_cmdp/solver.hpp"

#include <omp.h>
#include <umfpack.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Builds diag * I + scale * P_pi in CSR, merging the rows of each state's actions.
SpMat policy_matrix(const Cmdp& m, const Policy& pi, double diag, double scale) {
  const Index S = m.num_states, A = m.num_actions;
  SpMat M(S, S);
  std::vector<int> outer(S + 1, 0), inner;
  std::vector<double> values;
  inner.reserve(static_cast<std::size_t>(m.P.nonZeros() / std::max<Index>(A, 1) + S));
  values.reserve(inner.capacity());

  // Scatter each state's next-state probabilities into a dense accumulator.
  std::vector<double> acc(S, 0.0);
  std::vector<char> used(S, 0);
  std::vector<int> cols;
  for (Index s = 0; s < S; ++s) {
    cols.clear();
    auto add = [&](int c, double v) {
      if (!used[c]) {
        used[c] = 1;
        cols.push_back(c);
      }
      acc[c] += v;
    };
    if (diag != 0.0) add(static_cast<int>(s), diag);
    for (Index a = 0; a < A; ++a) {
      const double p = pi(s, a);
      if (p == 0.0) continue;
      const Index row = m.sa(s, a);
      for (int k = m.P.outerIndexPtr()[row]; k < m.P.outerIndexPtr()[row + 1]; ++k)
        add(m.P.innerIndexPtr()[k], scale * p * m.P.valuePtr()[k]);
    }
    std::sort(cols.begin(), cols.end());
    for (int c : cols) {
      inner.push_back(c);
      values.push_back(acc[c]);
      acc[c] = 0.0;
      used[c] = 0;
    }
    outer[s + 1] = static_cast<int>(inner.size());
  }

  // Hand the CSR arrays to Eigen.
  M.resizeNonZeros(static_cast<Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), M.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), M.innerIndexPtr());
  std::copy(values.begin(), values.end(), M.valuePtr());
  return M;
}

// Systems with fewer rows than this are solved on one thread.
constexpr Index kParallelRows = 100000;

// Runs body(begin, end, partial) over a static split of [0, n) on the OpenMP threads;
// each thread writes its partial sums to its own slot, and the slots are added in
// thread order, so every reduction is bit-for-bit reproducible for a thread count.
template <int W, typename Body>
std::array<double, W> reduce_rows(Index n, std::vector<std::array<double, W>>& slots, Body body) {
  const int threads = static_cast<int>(slots.size());
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    std::array<double, W> local{};
    body(n * t / nt, n * (t + 1) / nt, local);
    slots[t] = local;
  }
  std::array<double, W> total{};
  for (const auto& p : slots)
    for (int c = 0; c < W; ++c) total[c] += p[c];
  return total;
}

// Row i of Y = M X for K columns stored row-major (X(i, c) at x[i * K + c]).
template <int K>
inline void spmm_row(const SpMat& M, const double* x, double* y, Index i) {
  const int* outer = M.outerIndexPtr();
  const int* inner = M.innerIndexPtr();
  const double* val = M.valuePtr();
  double acc[K] = {};
  for (int p = outer[i]; p < outer[i + 1]; ++p) {
    const double v = val[p];
    const double* xr = x + static_cast<Index>(inner[p]) * K;
    for (int c = 0; c < K; ++c) acc[c] += v * xr[c];
  }
  for (int c = 0; c < K; ++c) y[i * K + c] = acc[c];
}

// Block BiCGSTAB (right Jacobi preconditioning) for M X = B with K columns that share
// every pass over M: five fused passes per iteration, two of them products with M.
// Seven n x K blocks: s overwrites r and z overwrites y (x takes its alpha y step
// before y is reused), which saves memory traffic as well as memory.
// A column stops once its residual is at most half its target; it is then frozen
// (its step sizes set to 0). Up to four restarts from the true residual absorb
// round-off drift. Returns false on breakdown or when a target is not met.
template <int K>
bool block_bicgstab(const SpMat& M, const RowMat& B, RowMat& Xout,
                    const std::vector<double>& target, int max_iterations, int& iterations) {
  using Block =
      Eigen::Matrix<double, Eigen::Dynamic, K, K == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  const Index n = M.rows();
  Vec inv_diag(n);
  for (Index i = 0; i < n; ++i) inv_diag[i] = 1.0 / M.coeff(i, i);
  Block X = Xout, R(n, K), Rh(n, K), P(n, K), V(n, K), Y(n, K), T(n, K);
  double *x = X.data(), *r = R.data(), *rh = Rh.data(), *p = P.data(), *v = V.data(), *y = Y.data(),
         *t = T.data();
  double* const s = r;  // s_k lives in r's storage
  double* const z = y;  // z_k lives in y's storage
  const double* dinv = inv_diag.data();
  const double* b = B.data();
  // Threads only pay off on large systems (fork-join per pass costs microseconds).
  const int threads = n >= kParallelRows ? omp_get_max_threads() : 1;
  std::vector<std::array<double, K>> slots1(threads);
  std::vector<std::array<double, 2 * K>> slots2(threads);
  std::array<double, K> rho{}, alpha{}, omega{}, beta{};
  std::array<bool, K> active{};

  for (int restart = 0; restart < 4; ++restart) {
    // True residual R = B - M X; restart the recurrences from it; rho = <rh, r>.
    const auto rr = reduce_rows<K>(n, slots1, [&](Index i0, Index i1, std::array<double, K>& acc) {
      for (Index i = i0; i < i1; ++i) {
        spmm_row<K>(M, x, r, i);
        for (int c = 0; c < K; ++c) {
          const Index j = i * K + c;
          r[j] = b[j] - r[j];
          rh[j] = r[j];
          p[j] = v[j] = 0.0;
          acc[c] += r[j] * r[j];
        }
      }
    });
    bool any = false;
    for (int c = 0; c < K; ++c) {
      alpha[c] = omega[c] = 1.0;
      rho[c] = rr[c];
      active[c] = !(R.col(c).template lpNorm<Eigen::Infinity>() <= target[c]);
      any = any || active[c];
    }
    if (!any) break;

    for (int it = 0; it < max_iterations && any; ++it) {
      ++iterations;
      // Pass 1: p = r + beta (p - omega v), y = K^-1 p (beta from the last pass 5).
      for (int c = 0; c < K; ++c) beta[c] = active[c] ? beta[c] : 0.0;
#pragma omp parallel for schedule(static) num_threads(threads)
      for (Index i = 0; i < n; ++i)
        for (int c = 0; c < K; ++c) {
          const Index j = i * K + c;
          p[j] = r[j] + beta[c] * (p[j] - omega[c] * v[j]);
          y[j] = dinv[i] * p[j];
        }
      // Pass 2: v = M y and <rh, v>; alpha = rho / <rh, v>.
      const auto rv =
          reduce_rows<K>(n, slots1, [&](Index i0, Index i1, std::array<double, K>& acc) {
            for (Index i = i0; i < i1; ++i) {
              spmm_row<K>(M, y, v, i);
              for (int c = 0; c < K; ++c) acc[c] += rh[i * K + c] * v[i * K + c];
            }
          });
      for (int c = 0; c < K; ++c) {
        if (!active[c]) {
          alpha[c] = 0.0;
          continue;
        }
        if (rv[c] == 0.0 || !std::isfinite(rv[c])) return false;  // breakdown
        alpha[c] = rho[c] / rv[c];
      }
      // Pass 3: s = r - alpha v, x += alpha y, z = K^-1 s.
#pragma omp parallel for schedule(static) num_threads(threads)
      for (Index i = 0; i < n; ++i)
        for (int c = 0; c < K; ++c) {
          const Index j = i * K + c;
          s[j] = r[j] - alpha[c] * v[j];
          x[j] += alpha[c] * y[j];
          z[j] = dinv[i] * s[j];
        }
      // Pass 4: t = M z, <t, s> and <t, t>; omega = <t, s> / <t, t>.
      const auto ts =
          reduce_rows<2 * K>(n, slots2, [&](Index i0, Index i1, std::array<double, 2 * K>& acc) {
            for (Index i = i0; i < i1; ++i) {
              spmm_row<K>(M, z, t, i);
              for (int c = 0; c < K; ++c) {
                const Index j = i * K + c;
                acc[c] += t[j] * s[j];
                acc[K + c] += t[j] * t[j];
              }
            }
          });
      for (int c = 0; c < K; ++c) omega[c] = active[c] && ts[K + c] > 0.0 ? ts[c] / ts[K + c] : 0.0;
      // Pass 5: x += omega z, r = s - omega t, <rh, r> and max |r|.
      const auto next =
          reduce_rows<2 * K>(n, slots2, [&](Index i0, Index i1, std::array<double, 2 * K>& acc) {
            for (Index i = i0; i < i1; ++i)
              for (int c = 0; c < K; ++c) {
                const Index j = i * K + c;
                x[j] += omega[c] * z[j];
                r[j] = s[j] - omega[c] * t[j];
                acc[c] += rh[j] * r[j];
                acc[K + c] = std::max(acc[K + c], std::abs(r[j]));
              }
          });
      // Sums add the thread maxima: an upper bound of max |r|, safe for stopping.
      any = false;
      for (int c = 0; c < K; ++c) {
        if (!std::isfinite(next[K + c])) return false;
        if (active[c] && next[K + c] <= 0.5 * target[c]) active[c] = false;
        if (active[c]) {
          if (next[c] == 0.0 || omega[c] == 0.0) return false;  // breakdown
          beta[c] = (next[c] / rho[c]) * (alpha[c] / omega[c]);
          rho[c] = next[c];
        }
        any = any || active[c];
      }
    }
  }

  // Converged only if the true residual meets every target.
  Xout = X;
  Block MX(n, K);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (Index i = 0; i < n; ++i) spmm_row<K>(M, x, MX.data(), i);
  for (int c = 0; c < K; ++c)
    if (!((B.col(c) - MX.col(c)).template lpNorm<Eigen::Infinity>() <= target[c])) return false;
  return true;
}

}  // namespace

SpMat policy_transition_matrix(const Cmdp& m, const Policy& pi) {
  return policy_matrix(m, pi, 0.0, 1.0);
}

double relative_residual(const SpMat& M, const Vec& x, const Vec& b) {
  const Vec r = b - M * x;
  return r.lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

// UMFPACK factorization of M. The CSR arrays of M are the CSC arrays of M^T, so
// UMFPACK factors M^T: system UMFPACK_At solves M x = b, UMFPACK_A solves M^T x = b.
class PolicySystem::Lu {
 public:
  explicit Lu(const SpMat& M) : M_(M) {
    const int n = static_cast<int>(M.rows());
    umfpack_di_defaults(control_);
    void* symbolic = nullptr;
    int status = umfpack_di_symbolic(n, n, M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(),
                                     &symbolic, control_, nullptr);
    if (status != UMFPACK_OK)
      throw NumericalError("UMFPACK symbolic factorization failed (status " +
                           std::to_string(status) + ")");
    status = umfpack_di_numeric(M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(), symbolic,
                                &numeric_, control_, nullptr);
    umfpack_di_free_symbolic(&symbolic);
    if (status != UMFPACK_OK)
      throw NumericalError("UMFPACK numeric factorization failed (status " +
                           std::to_string(status) + ")");
  }
  ~Lu() { umfpack_di_free_numeric(&numeric_); }
  Lu(const Lu&) = delete;
  Lu& operator=(const Lu&) = delete;

  Vec solve(const Vec& b, bool transposed) const {
    Vec x(b.size());
    const int sys = transposed ? UMFPACK_A : UMFPACK_At;
    const int status = umfpack_di_solve(sys, M_.outerIndexPtr(), M_.innerIndexPtr(), M_.valuePtr(),
                                        x.data(), b.data(), numeric_, control_, nullptr);
    if (status != UMFPACK_OK)
      throw NumericalError("UMFPACK solve failed (status " + std::to_string(status) + ")");
    return x;
  }

 private:
  const SpMat& M_;
  double control_[UMFPACK_CONTROL];
  void* numeric_ = nullptr;
};

PolicySystem::PolicySystem(const Cmdp& m, const Policy& pi, const SolveOptions& options)
    : options_(options) {
  const auto t0 = Clock::now();
  M_ = policy_matrix(m, pi, 1.0, -m.gamma);
  const bool use_lu =
      options.solver == SolverKind::LU ||
      (options.solver == SolverKind::Auto && m.num_states <= options.auto_lu_max_states);
  report_.solver = use_lu ? SolverKind::LU : SolverKind::Krylov;
  if (use_lu) ensure_lu();
  report_.seconds += seconds_since(t0);
}

PolicySystem::~PolicySystem() = default;

void PolicySystem::ensure_lu() {
  if (!lu_) lu_ = std::make_unique<Lu>(M_);
}

Mat PolicySystem::solve(const Mat& B) {
  const auto t0 = Clock::now();
  Mat X = report_.solver == SolverKind::LU ? solve_lu(B, false) : solve_krylov(B, false);
  report_.seconds += seconds_since(t0);
  return X;
}

Vec PolicySystem::solve_transposed(const Vec& b) {
  const auto t0 = Clock::now();
  Vec x = report_.solver == SolverKind::LU ? solve_lu(Mat(b), true).col(0)
                                           : solve_krylov(Mat(b), true).col(0);
  report_.seconds += seconds_since(t0);
  return x;
}

Mat PolicySystem::solve_lu(const Mat& B, bool transposed) {
  ensure_lu();
  Mat X(B.rows(), B.cols());
  for (Index c = 0; c < B.cols(); ++c) {
    const Vec b = B.col(c);
    // Solve, then refine with the residual until it is well below the tolerance.
    auto residual_of = [&](const Vec& x) -> Vec {
      return transposed ? Vec(b - M_.transpose() * x) : Vec(b - M_ * x);
    };
    const double scale = std::max(1.0, b.lpNorm<Eigen::Infinity>());
    Vec x = lu_->solve(b, transposed);
    Vec r = residual_of(x);
    double res = r.lpNorm<Eigen::Infinity>() / scale;
    for (int k = 0; k < options_.max_refinements && res > options_.tolerance * 1e-3; ++k) {
      x += lu_->solve(r, transposed);
      r = residual_of(x);
      const double next = r.lpNorm<Eigen::Infinity>() / scale;
      ++report_.iterations;
      const bool improved = next < res;
      res = next;
      if (!improved) break;
    }
    if (!(res <= options_.tolerance))
      throw NumericalError(
          std::isfinite(res)
              ? fmt::format("sparse LU residual {:.3g} above tolerance {:.3g} after refinement",
                            res, options_.tolerance)
              : fmt::format("sparse LU residual is {} (the right-hand side or the solution "
                            "overflowed; rewards and costs near 1e308 are out of reach)",
                            res));
    report_.residual = std::max(report_.residual, res);
    X.col(c) = x;
  }
  return X;
}

Mat PolicySystem::solve_krylov(const Mat& B, bool transposed) {
  if (transposed && !Mt_) Mt_ = std::make_unique<SpMat>(M_.transpose());
  const SpMat& M = transposed ? *Mt_ : M_;
  Mat X(B.rows(), B.cols());

  // Solve in blocks of at most two columns that share each pass over M.
  for (Index c0 = 0; c0 < B.cols(); c0 += 2) {
    const Index k = std::min<Index>(2, B.cols() - c0);
    const RowMat Bk = B.middleCols(c0, k);
    std::vector<double> target(k);
    for (Index c = 0; c < k; ++c)
      target[c] = options_.tolerance * std::max(1.0, Bk.col(c).lpNorm<Eigen::Infinity>());
    RowMat Xk = RowMat::Zero(B.rows(), k);
    const bool ok = k == 2 ? block_bicgstab<2>(M, Bk, Xk, target, options_.krylov_max_iterations,
                                               report_.iterations)
                           : block_bicgstab<1>(M, Bk, Xk, target, options_.krylov_max_iterations,
                                               report_.iterations);
    if (!ok || !Xk.allFinite()) {
      // BiCGSTAB stalled: fall back to LU from here on, and say so in the report.
      report_.fell_back = true;
      report_.solver = SolverKind::LU;
      X.rightCols(B.cols() - c0) = solve_lu(B.rightCols(B.cols() - c0), transposed);
      return X;
    }
    for (Index c = 0; c < k; ++c) {
      const double res = relative_residual(M, Xk.col(c), Bk.col(c));
      report_.residual = std::max(report_.residual, res);
    }
    X.middleCols(c0, k) = Xk;
  }
  return X;
}

}  // namespace mice::cmdp
