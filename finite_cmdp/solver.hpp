// Exact linear solves of the policy system (I - gamma P_pi) x = b and its transpose.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "finite_cmdp/model.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// Linear solver of the policy system.
enum class SolverKind {
  Auto,    ///< sparse LU up to SolveOptions::auto_lu_max_states states, BiCGSTAB above
  LU,      ///< direct sparse LU (SuiteSparse UMFPACK) with iterative refinement
  Krylov,  ///< block BiCGSTAB with a Jacobi preconditioner, falling back to LU if it stalls
};
/// Names of SolverKind's values (lib/params.hpp).
constexpr std::array<EnumName<SolverKind>, 3> enum_names(SolverKind) {
  return {{
      {SolverKind::Auto, "auto"},
      {SolverKind::LU, "lu"},
      {SolverKind::Krylov, "krylov"},
  }};
}

/// Options of every exact solve. The residual of each solve is the relative
/// infinity norm ||b - M x||_inf / max(1, ||b||_inf); a solve that cannot bring it
/// below `tolerance` throws NumericalError instead of returning a wrong answer.
struct SolveOptions {
  /// Which solver to use (a key users can force).
  SolverKind solver = SolverKind::Auto;
  /// Residual every solve must reach.
  double tolerance = 1e-10;
  /// Auto picks LU up to this many states and BiCGSTAB above: LU fill-in grows
  /// superlinearly on grids (measured crossover in docs/benchmarks.md).
  Index auto_lu_max_states = 10000;
  /// Iterative-refinement steps allowed after an LU solve.
  int max_refinements = 5;
  /// BiCGSTAB iteration limit for each of its (at most four) restarts.
  int krylov_max_iterations = 4000;
};

/// What the solves of one system did: the worst residual and the total time.
struct SolveReport {
  SolverKind solver = SolverKind::LU;  ///< solver actually used (after any fallback)
  double residual = 0.0;               ///< largest residual over all solves
  double seconds = 0.0;                ///< setup (factorization) plus solves
  int iterations = 0;                  ///< Krylov iterations, or LU refinement steps
  bool fell_back = false;              ///< Krylov did not converge and LU took over
};

/// The linear system M = I - gamma P_pi of one policy, set up once and solved for
/// many right-hand sides: values M x = b, occupancies M^T x = b.
class PolicySystem {
 public:
  PolicySystem(const Cmdp& m, const Policy& pi, const SolveOptions& options = {});
  ~PolicySystem();
  PolicySystem(const PolicySystem&) = delete;
  PolicySystem& operator=(const PolicySystem&) = delete;

  /// Solves M X = B for all columns of B at once (values of per-state stage costs).
  Mat solve(const Mat& B);
  /// Solves M x = b.
  Vec solve(const Vec& b) { return solve(Mat(b)).col(0); }
  /// Solves M^T x = b (occupancy measures).
  Vec solve_transposed(const Vec& b);

  /// The matrix M = I - gamma P_pi (CSR).
  const SpMat& matrix() const { return M_; }
  /// Worst residual and total time so far.
  const SolveReport& report() const { return report_; }

 private:
  class Lu;
  Mat solve_lu(const Mat& B, bool transposed);
  Mat solve_krylov(const Mat& B, bool transposed);
  void ensure_lu();

  SpMat M_;
  SolveOptions options_;
  SolveReport report_;
  std::unique_ptr<Lu> lu_;
  std::unique_ptr<SpMat> Mt_;
};

/// Builds P_pi (S x S): P_pi(s, s') = sum_a pi(a|s) P(s'|s, a).
SpMat policy_transition_matrix(const Cmdp& m, const Policy& pi);

/// Relative infinity-norm residual ||b - M x||_inf / max(1, ||b||_inf).
double relative_residual(const SpMat& M, const Vec& x, const Vec& b);

}  // namespace mice::cmdp
