// Exact rational arithmetic for certificates: a finite CMDP whose numbers are the
// rationals its doubles denote, exact policy evaluation by Gaussian elimination, and
// rigorous enclosures [lo, hi] of the few nonlinear quantities (sqrt, log) by MPFR's
// directed rounding. Used by `mice prove --certify` (proofs_check/certify.hpp).
#pragma once

#include <string>
#include <vector>

#include <boost/multiprecision/gmp.hpp>

#include "finite_cmdp/model.hpp"

namespace mice::proofs {

/// An exact rational (GMP's mpq_t through Boost.Multiprecision), without expression
/// templates so that every expression is a Rational.
using Rational = boost::multiprecision::number<boost::multiprecision::gmp_rational,
                                               boost::multiprecision::et_off>;
/// A vector of rationals.
using QVec = std::vector<Rational>;

/// A dense row-major matrix of rationals.
class QMat {
 public:
  QMat() = default;
  /// rows x cols zeros.
  QMat(Index rows, Index cols)
      : rows_(rows), cols_(cols), v_(static_cast<std::size_t>(rows * cols)) {}
  Index rows() const { return rows_; }
  Index cols() const { return cols_; }
  Rational& operator()(Index r, Index c) { return v_[static_cast<std::size_t>(r * cols_ + c)]; }
  const Rational& operator()(Index r, Index c) const {
    return v_[static_cast<std::size_t>(r * cols_ + c)];
  }

 private:
  Index rows_ = 0, cols_ = 0;
  std::vector<Rational> v_;
};

/// The exact rationals of a matrix of doubles (every finite double is a rational).
QMat to_rational(const RowMat& m);
/// The exact rationals of a vector of doubles.
QVec to_rational(const Vec& v);
/// The rows of `m` each divided by its exact sum, so that every row of a distribution
/// sums to exactly 1; `change` is raised to the largest |q - m| (a few ulps for rows read
/// from a file, whose doubles sum to 1 only up to rounding).
QMat to_distribution_rows(const RowMat& m, double& change);

/// A finite CMDP in exact rationals: P's rows and rho on the simplex exactly.
struct QCmdp {
  Index S = 0, A = 0;
  /// Row sa(s, a) of P as (s', P(s' | s, a)) for P(s' | s, a) != 0.
  std::vector<std::vector<std::pair<Index, Rational>>> P;
  QMat R, C;  ///< reward and extrinsic cost, S x A
  QVec rho;   ///< initial distribution
  Rational gamma, threshold;
  Index sa(Index s, Index a) const { return s * A + a; }
};

/// The model's doubles as exact rationals, P's rows and rho divided by their exact sums;
/// `change` is raised to the largest change that made.
QCmdp to_rational(const cmdp::Cmdp& m, double& change);

/// pi . stage: sum_a pi(a|s) stage(s, a), one per state.
QVec policy_average(const QMat& pi, const QMat& stage);
/// sum_s u(s) v(s).
Rational dot(const QVec& u, const QVec& v);
/// max_s |v(s)|.
Rational max_abs(const QVec& v);

/// Solves M X = B exactly by Gaussian elimination (throws NumericalError if M is singular).
QMat solve(QMat M, QMat B);
/// Solves (I - gamma P_pi) X = B exactly (B has S rows, any number of columns) by Gaussian
/// elimination. I - gamma P_pi is strictly diagonally dominant (each row of gamma P_pi sums
/// to gamma < 1), so it is invertible; a zero pivot is swapped all the same.
QMat solve_values(const QCmdp& m, const QMat& pi, const QMat& B);
/// V^pi of the stage cost `stage` (S x A): solve_values with B = pi . stage.
QVec values(const QCmdp& m, const QMat& pi, const QMat& stage);
/// The normalized discounted occupancy d^pi: (I - gamma P_pi)^T d = (1 - gamma) rho.
QVec occupancy(const QCmdp& m, const QMat& pi);
/// Q(s, a) = stage(s, a) + gamma sum_s' P(s'|s, a) V(s').
QMat q_values(const QCmdp& m, const QVec& V, const QMat& stage);
/// The advantage Q(s, a) - V(s) of `stage` under the policy whose values are V.
QMat advantages(const QCmdp& m, const QVec& V, const QMat& stage);

/// A closed interval of rationals known to contain a real number.
struct Enclosure {
  Rational lo, hi;
  /// The point interval [q, q].
  static Enclosure exactly(const Rational& q) { return {q, q}; }
  /// hi - lo.
  Rational width() const { return hi - lo; }
};
Enclosure operator+(const Enclosure& a, const Enclosure& b);
Enclosure operator-(const Enclosure& a, const Enclosure& b);
/// The product of two enclosures (the extremes of the four corner products).
Enclosure operator*(const Enclosure& a, const Enclosure& b);
/// [min(a.lo, b.lo), min(a.hi, b.hi)]: encloses min(x, y) for x in a, y in b.
Enclosure min(const Enclosure& a, const Enclosure& b);
/// sqrt(q) for q >= 0, rounded outward at 256 bits.
Enclosure sqrt_enclosure(const Rational& q);
/// log(q) for q > 0, rounded outward at 256 bits.
Enclosure log_enclosure(const Rational& q);

/// The largest double <= q and the smallest double >= q.
double round_down(const Rational& q);
double round_up(const Rational& q);
/// q as "p/q" in decimal.
std::string to_string(const Rational& q);

}  // namespace mice::proofs
