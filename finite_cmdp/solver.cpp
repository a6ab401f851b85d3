#include "finite_cmdp/solver.hpp"

#include <umfpack.h>

#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "lib/error.hpp"

namespace mice::cmdp {

static_assert(sizeof(SuiteSparse_long) == sizeof(Index), "UMFPACK's long must match Index");

std::string to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::Auto: return "auto";
    case SolverKind::LU: return "lu";
    case SolverKind::Krylov: return "krylov";
  }
  return "?";
}

SolverKind solver_kind_from_string(const std::string& name, const std::string& where) {
  if (name == "auto") return SolverKind::Auto;
  if (name == "lu") return SolverKind::LU;
  if (name == "krylov") return SolverKind::Krylov;
  throw InputError(where, "unknown solver '" + name + "' (expected auto, lu or krylov)");
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Builds I - gamma * P_pi row by row, merging the rows of the actions of each state.
SpMat policy_matrix(const Cmdp& m, const Policy& pi, double diag, double scale) {
  const Index S = m.num_states, A = m.num_actions;
  SpMat M(S, S);
  std::vector<Index> outer(S + 1, 0);
  std::vector<Index> inner;
  std::vector<double> values;
  inner.reserve(m.P.nonZeros() / std::max<Index>(A, 1) + S);
  values.reserve(inner.capacity());

  // Scatter each state's next-state probabilities into a dense accumulator.
  std::vector<double> acc(S, 0.0);
  std::vector<char> used(S, 0);
  std::vector<Index> cols;
  for (Index s = 0; s < S; ++s) {
    cols.clear();
    auto add = [&](Index c, double v) {
      if (!used[c]) {
        used[c] = 1;
        cols.push_back(c);
      }
      acc[c] += v;
    };
    if (diag != 0.0) add(s, diag);
    for (Index a = 0; a < A; ++a) {
      const double p = pi(s, a);
      if (p == 0.0) continue;
      for (SpMat::InnerIterator it(m.P, m.sa(s, a)); it; ++it) add(it.col(), scale * p * it.value());
    }
    std::sort(cols.begin(), cols.end());
    for (Index c : cols) {
      inner.push_back(c);
      values.push_back(acc[c]);
      acc[c] = 0.0;
      used[c] = 0;
    }
    outer[s + 1] = static_cast<Index>(inner.size());
  }

  // Hand the CSR arrays to Eigen.
  M.resizeNonZeros(static_cast<Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), M.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), M.innerIndexPtr());
  std::copy(values.begin(), values.end(), M.valuePtr());
  return M;
}

}  // namespace

SpMat policy_transition_matrix(const Cmdp& m, const Policy& pi) { return policy_matrix(m, pi, 0.0, 1.0); }

double relative_residual(const SpMat& M, const Vec& x, const Vec& b) {
  const Vec r = b - M * x;
  return r.lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

// UMFPACK factorization of M. The CSR arrays of M are the CSC arrays of M^T, so
// UMFPACK factors M^T: system UMFPACK_At solves M x = b, UMFPACK_A solves M^T x = b.
class PolicySystem::Lu {
 public:
  explicit Lu(const SpMat& M) : M_(M) {
    const auto n = static_cast<SuiteSparse_long>(M.rows());
    umfpack_dl_defaults(control_);
    void* symbolic = nullptr;
    int status = umfpack_dl_symbolic(n, n, M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(),
                                     &symbolic, control_, nullptr);
    if (status != UMFPACK_OK) throw NumericalError("UMFPACK symbolic factorization failed (status " + std::to_string(status) + ")");
    status = umfpack_dl_numeric(M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(), symbolic,
                                &numeric_, control_, nullptr);
    umfpack_dl_free_symbolic(&symbolic);
    if (status != UMFPACK_OK) throw NumericalError("UMFPACK numeric factorization failed (status " + std::to_string(status) + ")");
  }
  ~Lu() { umfpack_dl_free_numeric(&numeric_); }

  Vec solve(const Vec& b, bool transposed) const {
    Vec x(b.size());
    const int sys = transposed ? UMFPACK_A : UMFPACK_At;
    const int status = umfpack_dl_solve(sys, M_.outerIndexPtr(), M_.innerIndexPtr(), M_.valuePtr(),
                                        x.data(), b.data(), numeric_, control_, nullptr);
    if (status != UMFPACK_OK) throw NumericalError("UMFPACK solve failed (status " + std::to_string(status) + ")");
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
  const bool use_lu = options.solver == SolverKind::LU ||
                      (options.solver == SolverKind::Auto && m.num_states <= options.auto_lu_max_states);
  report_.solver = use_lu ? SolverKind::LU : SolverKind::Krylov;
  if (use_lu) ensure_lu();
  report_.seconds += seconds_since(t0);
}

PolicySystem::~PolicySystem() = default;

void PolicySystem::ensure_lu() {
  if (!lu_) lu_ = std::make_unique<Lu>(M_);
}

Vec PolicySystem::solve(const Vec& b) {
  const auto t0 = Clock::now();
  Vec x = report_.solver == SolverKind::LU ? solve_lu(b, false) : solve_krylov(b, false);
  report_.seconds += seconds_since(t0);
  return x;
}

Vec PolicySystem::solve_transposed(const Vec& b) {
  const auto t0 = Clock::now();
  Vec x = report_.solver == SolverKind::LU ? solve_lu(b, true) : solve_krylov(b, true);
  report_.seconds += seconds_since(t0);
  return x;
}

Vec PolicySystem::solve_lu(const Vec& b, bool transposed) {
  ensure_lu();
  // Solve, then refine with the residual until it is below the tolerance.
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
    if (!(next < res)) {
      res = next;
      break;
    }
    res = next;
  }
  if (!(res <= options_.tolerance))
    throw NumericalError("sparse LU residual " + std::to_string(res) + " above tolerance " +
                         std::to_string(options_.tolerance) + " after refinement");
  report_.residual = std::max(report_.residual, res);
  return x;
}

Vec PolicySystem::solve_krylov(const Vec& b, bool transposed) {
  if (transposed && !Mt_) Mt_ = std::make_unique<SpMat>(M_.transpose());
  const SpMat& M = transposed ? *Mt_ : M_;
  const double scale = std::max(1.0, b.lpNorm<Eigen::Infinity>());
  const double b2 = b.norm();
  if (b2 == 0.0) return Vec::Zero(b.size());

  // BiCGSTAB stops on the relative 2-norm; start where an evenly spread residual
  // meets the infinity-norm target, and tighten 100x per round until it does.
  Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> solver;
  solver.setMaxIterations(options_.krylov_max_iterations);
  solver.compute(M);
  double eigen_tol = options_.tolerance * scale * std::sqrt(static_cast<double>(b.size())) / b2 * 0.1;
  Vec x = Vec::Zero(b.size());
  double res = 1.0;
  for (int round = 0; round < 4; ++round) {
    solver.setTolerance(std::max(eigen_tol, 1e-16));
    x = solver.solveWithGuess(b, x);
    report_.iterations += static_cast<int>(solver.iterations());
    res = (b - M * x).lpNorm<Eigen::Infinity>() / scale;
    if (res <= options_.tolerance) break;
    eigen_tol *= 1e-2;
  }
  if (res <= options_.tolerance && x.allFinite()) {
    report_.residual = std::max(report_.residual, res);
    return x;
  }

  // BiCGSTAB stalled: fall back to LU from here on, and say so in the report.
  report_.fell_back = true;
  report_.solver = SolverKind::LU;
  return solve_lu(b, transposed);
}

}  // namespace mice::cmdp
