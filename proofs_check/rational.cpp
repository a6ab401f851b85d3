#include "proofs_check/rational.hpp"

#include <algorithm>
#include <cmath>

#include <mpfr.h>

#include "lib/error.hpp"

namespace mice::proofs {

namespace {

// Precision of MPFR's outward-rounded sqrt and log: far below any slack a certificate
// decides, far above a double's 53 bits.
constexpr mpfr_prec_t kBits = 256;

// An MPFR number that frees itself.
struct Mpfr {
  mpfr_t v;
  Mpfr() { mpfr_init2(v, kBits); }
  ~Mpfr() { mpfr_clear(v); }
  Mpfr(const Mpfr&) = delete;
  Mpfr& operator=(const Mpfr&) = delete;
};

// The exact rational value of an MPFR number (finite).
Rational from_mpfr(const Mpfr& f) {
  Rational q;
  mpfr_get_q(q.backend().data(), f.v);
  return q;
}

// f(q) rounded in direction `rnd`, where the rational argument is first rounded the same
// way (f increasing, so both roundings move the result the same way).
template <typename F>
Rational directed(const Rational& q, mpfr_rnd_t rnd, F f) {
  Mpfr x, y;
  mpfr_set_q(x.v, q.backend().data(), rnd);
  f(y.v, x.v, rnd);
  return from_mpfr(y);
}

}  // namespace

QMat to_rational(const RowMat& m) {
  QMat q(m.rows(), m.cols());
  for (Index r = 0; r < m.rows(); ++r)
    for (Index c = 0; c < m.cols(); ++c) q(r, c) = Rational(m(r, c));
  return q;
}

QVec to_rational(const Vec& v) {
  QVec q(static_cast<std::size_t>(v.size()));
  for (Index i = 0; i < v.size(); ++i) q[static_cast<std::size_t>(i)] = Rational(v[i]);
  return q;
}

// Divides each of `row`'s entries by their exact sum; raises `change`.
void normalize_row(std::vector<Rational*> row, double& change) {
  Rational sum = 0;
  for (const Rational* x : row) sum += *x;
  if (sum <= 0) throw InputError("certify", "a distribution row sums to 0 or less");
  for (Rational* x : row) {
    const Rational before = *x;
    *x /= sum;
    change = std::max(change, std::abs(static_cast<double>(Rational(*x - before))));
  }
}

QMat to_distribution_rows(const RowMat& m, double& change) {
  QMat q = to_rational(m);
  for (Index r = 0; r < q.rows(); ++r) {
    std::vector<Rational*> row;
    for (Index c = 0; c < q.cols(); ++c) row.push_back(&q(r, c));
    normalize_row(row, change);
  }
  return q;
}

QCmdp to_rational(const cmdp::Cmdp& m, double& change) {
  QCmdp q;
  q.S = m.num_states;
  q.A = m.num_actions;
  q.P.resize(static_cast<std::size_t>(q.S * q.A));
  for (Index r = 0; r < m.P.outerSize(); ++r) {
    auto& row = q.P[static_cast<std::size_t>(r)];
    for (SpMat::InnerIterator it(m.P, r); it; ++it)
      if (it.value() != 0.0) row.emplace_back(it.col(), Rational(it.value()));
    std::vector<Rational*> ptrs;
    for (auto& [col, p] : row) ptrs.push_back(&p);
    normalize_row(ptrs, change);
  }
  q.R = to_rational(m.R);
  q.C = to_rational(m.C);
  q.rho = to_rational(m.rho);
  std::vector<Rational*> ptrs;
  for (Rational& x : q.rho) ptrs.push_back(&x);
  normalize_row(ptrs, change);
  q.gamma = Rational(m.gamma);
  q.threshold = Rational(m.threshold);
  return q;
}

QVec policy_average(const QMat& pi, const QMat& stage) {
  QVec out(static_cast<std::size_t>(pi.rows()));
  for (Index s = 0; s < pi.rows(); ++s)
    for (Index a = 0; a < pi.cols(); ++a)
      if (pi(s, a) != 0) out[static_cast<std::size_t>(s)] += pi(s, a) * stage(s, a);
  return out;
}

Rational dot(const QVec& u, const QVec& v) {
  Rational sum = 0;
  for (std::size_t i = 0; i < u.size(); ++i)
    if (u[i] != 0) sum += u[i] * v[i];
  return sum;
}

Rational max_abs(const QVec& v) {
  Rational m = 0;
  for (const Rational& x : v) m = std::max(m, Rational(abs(x)));
  return m;
}

namespace {

// I - gamma P_pi, S x S, or its transpose.
QMat system_matrix(const QCmdp& m, const QMat& pi, bool transpose) {
  QMat M(m.S, m.S);
  for (Index s = 0; s < m.S; ++s) {
    M(s, s) += 1;
    for (Index a = 0; a < m.A; ++a) {
      if (pi(s, a) == 0) continue;
      const Rational w = m.gamma * pi(s, a);
      for (const auto& [next, p] : m.P[static_cast<std::size_t>(m.sa(s, a))])
        (transpose ? M(next, s) : M(s, next)) -= w * p;
    }
  }
  return M;
}

}  // namespace

// Solves M X = B by fraction-free (Bareiss) elimination over the integers: each row of
// [M | B] is scaled by the lcm of its denominators, then step k replaces every entry
// below and right of the pivot by (p_k a_ij - a_ik a_kj) / p_{k-1}, an exact division
// (Bareiss 1968, eq. 4), so no gcd is taken inside the O(n^3) loop and the entries grow
// only linearly; the back substitution is in rationals.
QMat solve(QMat M, QMat B) {
  using Integer =
      boost::multiprecision::number<boost::multiprecision::gmp_int, boost::multiprecision::et_off>;
  const Index n = M.rows(), k = B.cols(), w = n + k;
  std::vector<Integer> a(static_cast<std::size_t>(n * w));
  const auto at = [&](Index r, Index c) -> Integer& {
    return a[static_cast<std::size_t>(r * w + c)];
  };
  for (Index r = 0; r < n; ++r) {
    Integer scale = 1;
    for (Index c = 0; c < w; ++c) {
      const Rational& x = c < n ? M(r, c) : B(r, c - n);
      if (x != 0) scale = boost::multiprecision::lcm(scale, Integer(denominator(x)));
    }
    for (Index c = 0; c < w; ++c) {
      const Rational& x = c < n ? M(r, c) : B(r, c - n);
      at(r, c) = Integer(numerator(x)) * (scale / Integer(denominator(x)));
    }
  }
  Integer previous = 1, t;
  for (Index col = 0; col < n; ++col) {
    Index piv = col;
    while (piv < n && at(piv, col) == 0) ++piv;
    if (piv == n) throw NumericalError("certify: a singular linear system");
    if (piv != col)
      for (Index c = 0; c < w; ++c) std::swap(at(piv, c), at(col, c));
    const Integer& p = at(col, col);
    for (Index r = col + 1; r < n; ++r) {
      const Integer f = at(r, col);
      for (Index c = col + 1; c < w; ++c) {
        // a_rc = (p a_rc - f a_col,c) / previous, exactly.
        t = p * at(r, c) - f * at(col, c);
        mpz_divexact(at(r, c).backend().data(), t.backend().data(), previous.backend().data());
      }
      at(r, col) = 0;
    }
    previous = p;
  }
  for (Index r = n - 1; r >= 0; --r)
    for (Index c = 0; c < k; ++c) {
      Rational x(at(r, n + c));
      for (Index j = r + 1; j < n; ++j)
        if (at(r, j) != 0) x -= Rational(at(r, j)) * B(j, c);
      B(r, c) = x / Rational(at(r, r));
    }
  return B;
}

QMat solve_values(const QCmdp& m, const QMat& pi, const QMat& B) {
  return solve(system_matrix(m, pi, false), B);
}

QVec values(const QCmdp& m, const QMat& pi, const QMat& stage) {
  const QVec b = policy_average(pi, stage);
  QMat B(m.S, 1);
  for (Index s = 0; s < m.S; ++s) B(s, 0) = b[static_cast<std::size_t>(s)];
  const QMat X = solve_values(m, pi, B);
  QVec v(static_cast<std::size_t>(m.S));
  for (Index s = 0; s < m.S; ++s) v[static_cast<std::size_t>(s)] = X(s, 0);
  return v;
}

QVec occupancy(const QCmdp& m, const QMat& pi) {
  QMat B(m.S, 1);
  for (Index s = 0; s < m.S; ++s) B(s, 0) = (1 - m.gamma) * m.rho[static_cast<std::size_t>(s)];
  const QMat X = solve(system_matrix(m, pi, true), B);
  QVec d(static_cast<std::size_t>(m.S));
  for (Index s = 0; s < m.S; ++s) d[static_cast<std::size_t>(s)] = X(s, 0);
  return d;
}

QMat q_values(const QCmdp& m, const QVec& V, const QMat& stage) {
  QMat Q(m.S, m.A);
  for (Index s = 0; s < m.S; ++s)
    for (Index a = 0; a < m.A; ++a) {
      Rational next = 0;
      for (const auto& [s2, p] : m.P[static_cast<std::size_t>(m.sa(s, a))])
        next += p * V[static_cast<std::size_t>(s2)];
      Q(s, a) = stage(s, a) + m.gamma * next;
    }
  return Q;
}

QMat advantages(const QCmdp& m, const QVec& V, const QMat& stage) {
  QMat Q = q_values(m, V, stage);
  for (Index s = 0; s < m.S; ++s)
    for (Index a = 0; a < m.A; ++a) Q(s, a) -= V[static_cast<std::size_t>(s)];
  return Q;
}

Enclosure operator+(const Enclosure& a, const Enclosure& b) { return {a.lo + b.lo, a.hi + b.hi}; }

Enclosure operator-(const Enclosure& a, const Enclosure& b) { return {a.lo - b.hi, a.hi - b.lo}; }

Enclosure operator*(const Enclosure& a, const Enclosure& b) {
  const Rational p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {*std::min_element(p, p + 4), *std::max_element(p, p + 4)};
}

Enclosure min(const Enclosure& a, const Enclosure& b) {
  return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
}

Enclosure sqrt_enclosure(const Rational& q) {
  if (q < 0) throw NumericalError("certify: sqrt of a negative number");
  return {directed(q, MPFR_RNDD, mpfr_sqrt), directed(q, MPFR_RNDU, mpfr_sqrt)};
}

Enclosure log_enclosure(const Rational& q) {
  if (q <= 0) throw NumericalError("certify: log of a number <= 0");
  return {directed(q, MPFR_RNDD, mpfr_log), directed(q, MPFR_RNDU, mpfr_log)};
}

double round_down(const Rational& q) {
  Mpfr x;
  mpfr_set_prec(x.v, 53);
  mpfr_set_q(x.v, q.backend().data(), MPFR_RNDD);
  return mpfr_get_d(x.v, MPFR_RNDD);
}

double round_up(const Rational& q) {
  Mpfr x;
  mpfr_set_prec(x.v, 53);
  mpfr_set_q(x.v, q.backend().data(), MPFR_RNDU);
  return mpfr_get_d(x.v, MPFR_RNDU);
}

std::string to_string(const Rational& q) { return q.str(); }

}  // namespace mice::proofs
