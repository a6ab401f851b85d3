#include "proofs_check/certify.hpp"

#include <algorithm>
#include <optional>

#include <fmt/format.h>
#include "finite_cmdp/optimal.hpp"
#include "finite_cmdp/trust_region.hpp"

#include "lib/error.hpp"

namespace mice::proofs {

namespace {

using E = Enclosure;

// The instance in exact rationals.
struct QInstance {
  QCmdp m;
  QMat pi, next, ci;  // pi_k, pi', c^I
  Rational h, delta;
  Index horizon = 0;
  double change = 0.0;  // the largest change of putting rows on the simplex
};

QInstance exact_instance(const Instance& x) {
  QInstance q;
  q.m = to_rational(x.model, q.change);
  q.pi = to_distribution_rows(x.pi, q.change);
  q.next = to_distribution_rows(x.pi_next, q.change);
  q.ci = to_rational(x.intrinsic);
  q.h = Rational(x.h);
  q.delta = Rational(x.delta);
  q.horizon = x.horizon;
  return q;
}

QMat sum(const QMat& a, const QMat& b) {
  QMat out = a;
  for (Index r = 0; r < a.rows(); ++r)
    for (Index c = 0; c < a.cols(); ++c) out(r, c) += b(r, c);
  return out;
}

// min and max entry of a matrix.
Rational min_entry(const QMat& a) {
  Rational m = a(0, 0);
  for (Index r = 0; r < a.rows(); ++r)
    for (Index c = 0; c < a.cols(); ++c) m = std::min(m, a(r, c));
  return m;
}
Rational max_entry(const QMat& a) {
  Rational m = a(0, 0);
  for (Index r = 0; r < a.rows(); ++r)
    for (Index c = 0; c < a.cols(); ++c) m = std::max(m, a(r, c));
  return m;
}

// The certificate of a slack known exactly (inequality: rhs - lhs).
Certificate decided(const Rational& slack, const std::string& note = "") {
  Certificate c;
  c.slack = E::exactly(slack);
  c.verdict = slack < 0 ? Certified::kFails : Certified::kHolds;
  c.note = note;
  return c;
}

// The certificate of an identity lhs = rhs known exactly.
Certificate identity(const Rational& lhs, const Rational& rhs) {
  return decided(-Rational(abs(lhs - rhs)));
}

// The certificate of an enclosed slack.
Certificate enclosed(const E& slack, const std::string& note = "") {
  Certificate c;
  c.slack = slack;
  c.verdict = slack.hi < 0    ? Certified::kFails
              : slack.lo >= 0 ? Certified::kHolds
                              : Certified::kUndecided;
  c.note = note;
  return c;
}

// J^pi of `stage`: rho . V^pi.
Rational J(const QInstance& q, const QMat& pi, const QMat& stage) {
  return dot(q.m.rho, values(q.m, pi, stage));
}

// pdl, eq. 17, for the reward (variant 0) or c^E (variant 1).
Certificate pdl(const QInstance& q, std::size_t variant) {
  const QMat& stage = variant == 0 ? q.m.R : q.m.C;
  const QVec V = values(q.m, q.pi, stage);
  const QVec d_next = occupancy(q.m, q.next);
  const QVec abar = policy_average(q.next, advantages(q.m, V, stage));
  const Rational lhs = J(q, q.next, stage) - dot(q.m.rho, V);
  return identity(lhs, dot(d_next, abar) / (1 - q.m.gamma));
}

// lemma1, eq. 7 / 37, and lemma4, eq. 41 (`lemma4`: minus I on the right).
Certificate lemma1_or_4(const QInstance& q, bool lemma4) {
  const QVec VC = values(q.m, q.pi, q.m.C);
  const QMat A_EI = sum(advantages(q.m, VC, q.m.C), q.ci);
  const Rational trajectory = J(q, q.next, A_EI);
  if (!lemma4) return identity(J(q, q.next, sum(q.m.C, q.ci)) - dot(q.m.rho, VC), trajectory);
  return identity(J(q, q.next, q.m.C) - dot(q.m.rho, VC), trajectory - J(q, q.next, q.ci));
}

// ci_bounds: c_range, eq. 72 printed, t -> infinity, I truncated at t.
Certificate ci_bounds(const QInstance& q, std::size_t variant) {
  const Rational& g = q.m.gamma;
  const Rational cmin = min_entry(q.ci), cmax = max_entry(q.ci);
  if (variant == 0) return decided(std::min(cmin, q.h / 2 - cmax));
  Rational g_t = 1;
  for (Index k = 0; k < q.horizon; ++k) g_t *= g;
  const Rational factor = variant == 2 ? Rational(1 / (1 - g)) : Rational((1 - g_t) / (1 - g));
  Rational I;
  if (variant == 3) {
    // I_t = E[sum_{k<t} g^k c^I]: t steps of v <- c_pi' + g P_pi' v from 0.
    const QVec c = policy_average(q.next, q.ci);
    QVec v(static_cast<std::size_t>(q.m.S));
    for (Index k = 0; k < q.horizon; ++k) {
      QVec w = c;
      for (Index s = 0; s < q.m.S; ++s)
        for (Index a = 0; a < q.m.A; ++a) {
          if (q.next(s, a) == 0) continue;
          for (const auto& [s2, p] : q.m.P[static_cast<std::size_t>(q.m.sa(s, a))])
            w[static_cast<std::size_t>(s)] +=
                g * q.next(s, a) * p * v[static_cast<std::size_t>(s2)];
        }
      v = std::move(w);
    }
    I = dot(q.m.rho, v);
  } else {
    I = J(q, q.next, q.ci);
  }
  return decided(std::min(I - cmin * factor, q.h * factor / 2 - I));
}

// theorem1, eq. 14 / 43, printed (variant 0) and without the dropped term (variant 1).
Certificate theorem1(const QInstance& q, std::size_t variant) {
  const Rational& g = q.m.gamma;
  const QVec VC = values(q.m, q.pi, q.m.C);
  const QMat A_EI = sum(advantages(q.m, VC, q.m.C), q.ci);
  const QVec d = occupancy(q.m, q.pi);
  const QVec abar = policy_average(q.next, A_EI);
  const Rational eps = max_abs(abar);
  QVec term = abar;
  for (Index s = 0; s < q.m.S; ++s) {
    Rational tv = 0;
    for (Index a = 0; a < q.m.A; ++a) tv += abs(q.next(s, a) - q.pi(s, a));
    term[static_cast<std::size_t>(s)] += 2 * g * eps / (1 - g) * (tv / 2);
  }
  const QMat EI = sum(q.m.C, q.ci);
  const Rational lhs = J(q, q.next, EI) - J(q, q.pi, EI);
  Rational rhs = dot(d, term) / (1 - g);
  if (variant == 1) rhs -= dot(d, policy_average(q.pi, q.ci)) / (1 - g);
  return decided(rhs - lhs);
}

// Problem 9 at pi_k = pi, exactly: the occupancy d^{pi_k}, J_C(pi_k), A^EI and A_C of pi_k.
struct Problem9 {
  QVec d;
  Rational J_C;
  QMat A_C, A_EI;
};

Problem9 problem9(const QInstance& q) {
  Problem9 p;
  const QVec VC = values(q.m, q.pi, q.m.C);
  p.d = occupancy(q.m, q.pi);
  p.J_C = dot(q.m.rho, VC);
  p.A_C = advantages(q.m, VC, q.m.C);
  p.A_EI = sum(p.A_C, q.ci);
  return p;
}

// Whether pi1 is in problem 9's feasible set: the cost constraint exactly, the mean KL
// over d^{pi_k} enclosed (a state's KL is >= 0 by Gibbs' inequality; +inf where pi_k = 0
// < pi1). Returns kHolds (certified feasible), kFails (certified infeasible) or kUndecided.
Certified feasible(const QInstance& q, const Problem9& p, const QMat& pi1) {
  const Rational cost = p.J_C + dot(p.d, policy_average(pi1, p.A_EI)) / (1 - q.m.gamma);
  if (cost > q.m.threshold) return Certified::kFails;
  E kl = E::exactly(0);
  for (Index s = 0; s < q.m.S; ++s) {
    const Rational& ds = p.d[static_cast<std::size_t>(s)];
    if (ds == 0) continue;
    E row = E::exactly(0);
    for (Index a = 0; a < q.m.A; ++a) {
      if (pi1(s, a) == 0) continue;
      if (q.pi(s, a) == 0) return Certified::kFails;  // infinite KL in a visited state
      row = row + E::exactly(pi1(s, a)) * log_enclosure(pi1(s, a) / q.pi(s, a));
    }
    row.lo = std::max(row.lo, Rational(0));
    kl = kl + E::exactly(ds) * row;
  }
  if (kl.hi <= q.delta) return Certified::kHolds;
  if (kl.lo > q.delta) return Certified::kFails;
  return Certified::kUndecided;
}

// The bound's slack d - I + coef eps / (1-g)^2 - J_C(pi1) for one update pi1.
E bound_slack(const QInstance& q, const Problem9& p, const Problem9Form& f, const QMat& pi1) {
  const Rational& g = q.m.gamma;
  const E coef = f.coef_main_text ? sqrt_enclosure(2 * q.delta * g)
                                  : sqrt_enclosure(2 * q.delta) * E::exactly(g);
  const QVec VC1 = values(q.m, pi1, q.m.C);
  // eps_C with A_C^{pi_k} (CPO's) or with A_C^{pi1} (eq. 58's, exactly 0).
  const QMat A = f.eps_k ? p.A_C : advantages(q.m, VC1, q.m.C);
  const Rational eps = max_abs(policy_average(pi1, A));
  Rational I = 0;
  if (f.intrinsic == 1) I = J(q, pi1, q.ci);
  if (f.intrinsic == 2) I = dot(p.d, policy_average(pi1, q.ci)) / (1 - g);
  return E::exactly(q.m.threshold - I - dot(q.m.rho, VC1)) +
         coef * E::exactly(eps / ((1 - g) * (1 - g)));
}

// theorem2 and cpo_bound: the bound over the updates the double check bounds, each with
// its membership in problem 9's feasible set certified. An update on the boundary whose
// exact membership fails or stays open (its constraints met only up to rounding) is
// replaced by its pull (1 - t) pi1 + t target, t = 2^-40, 2^-30, 2^-20 or 2^-10, the first
// that is certified feasible, towards a target strictly inside the feasible set (the set
// is convex, so the pull is feasible for t large enough; its slack is within about t of
// pi1's).
Certificate problem9_bound_of_updates(const QInstance& q, const Instance& x, const Problem9Form& f,
                                      std::optional<E>& recomputed) {
  const Problem9 p = problem9(q);
  const std::vector<cmdp::Policy> updates = problem9_candidates(x);
  if (updates.empty()) {
    Certificate c;
    c.verdict = Certified::kNotApplicable;
    c.note = "problem 9 has no feasible update to bound";
    return c;
  }
  // The point to pull boundary updates towards: pi_k when it is certified feasible, else
  // the least-cost policy of the trust region shrunk to 1/2, 0.9, ... of its size, the
  // first that is certified feasible.
  std::optional<QMat> target;
  std::string target_name = "pi_k";
  if (feasible(q, p, q.pi) == Certified::kHolds) {
    target = q.pi;
  } else {
    const Exact e = solve_exact(x);
    const cmdp::TrustRegionProblem tr{x.pi,     e.pi.occupancy, e.pi.A_R,          e.A_EI,
                                      e.pi.J_C, x.model.gamma,  x.model.threshold, x.delta};
    for (const double fraction : {0.5, 0.9, 0.99, 0.999, 0.9999}) {
      double change = 0.0;
      QMat inner = to_distribution_rows(cmdp::trust_region_interior_point(tr, fraction), change);
      if (feasible(q, p, inner) != Certified::kHolds) continue;
      target = std::move(inner);
      target_name = "the least-cost policy of KL <= " + fmt::format("{}", fraction) + " delta";
      break;
    }
  }
  std::optional<Certificate> worst;  // the smallest upper end over certified updates
  bool open_negative = false;        // an undecided update that may violate the bound
  bool open_any = false;
  for (std::size_t k = 0; k < updates.size(); ++k) {
    double change = 0.0;
    QMat pi1 = to_distribution_rows(updates[k], change);
    const E own = bound_slack(q, p, f, pi1);
    recomputed = recomputed ? min(*recomputed, own) : own;
    std::string note = "update " + std::to_string(k + 1) + " of " + std::to_string(updates.size());
    Certified member = feasible(q, p, pi1);
    E slack = own;
    for (int bits = 40; member != Certified::kHolds && target && bits >= 10; bits -= 10) {
      // The smallest pull 2^-bits that makes the membership certain.
      const Rational t = Rational(1) / Rational(std::uint64_t{1} << bits);
      QMat pulled = pi1;
      for (Index s = 0; s < q.m.S; ++s)
        for (Index a = 0; a < q.m.A; ++a) pulled(s, a) = (1 - t) * pi1(s, a) + t * (*target)(s, a);
      if (feasible(q, p, pulled) != Certified::kHolds) continue;
      member = Certified::kHolds;
      slack = bound_slack(q, p, f, pulled);
      note += ", pulled 2^-" + std::to_string(bits) + " towards " + target_name;
    }
    if (member == Certified::kFails) continue;  // not an update the theorem is about
    if (member == Certified::kUndecided) {
      open_any = true;
      open_negative = open_negative || slack.lo < 0;
      continue;
    }
    if (!worst || slack.hi < worst->slack.hi) worst = enclosed(slack, note);
  }
  if (worst && worst->verdict == Certified::kFails) return *worst;
  if (!worst) {
    Certificate c;
    c.verdict = open_any ? Certified::kUndecided : Certified::kNotApplicable;
    c.note = open_any ? "no update's membership in problem 9's feasible set is decided"
                      : "no update is in problem 9's feasible set exactly";
    return c;
  }
  if (open_negative) {
    worst->verdict = Certified::kUndecided;
    worst->note += "; an update of undecided feasibility may violate the bound";
  }
  return *worst;
}

Certificate problem9_bound(const QInstance& q, const Instance& x, const Problem9Form& f) {
  std::optional<E> recomputed;  // the smallest slack over the updates as they are
  Certificate c = problem9_bound_of_updates(q, x, f, recomputed);
  if (recomputed) c.recomputed = *recomputed;
  return c;
}

// A deterministic policy as a matrix.
QMat deterministic(const std::vector<Index>& choice, Index A) {
  QMat pi(static_cast<Index>(choice.size()), A);
  for (std::size_t s = 0; s < choice.size(); ++s) pi(static_cast<Index>(s), choice[s]) = 1;
  return pi;
}

// Q*_C of min_pi J_C exactly: policy iteration from the greedy policy of the double
// solution until no action improves strictly (then Q*_C satisfies Bellman's equation
// exactly).
QMat min_cost_q(const QInstance& q, const Instance& x) {
  const cmdp::OptimalSolution star = cmdp::min_cost(x.model);
  std::vector<Index> mu(static_cast<std::size_t>(q.m.S));
  for (Index s = 0; s < q.m.S; ++s) star.Q.row(s).minCoeff(&mu[static_cast<std::size_t>(s)]);
  for (;;) {
    const QMat Q = q_values(q.m, values(q.m, deterministic(mu, q.m.A), q.m.C), q.m.C);
    bool changed = false;
    for (Index s = 0; s < q.m.S; ++s)
      for (Index a = 0; a < q.m.A; ++a)
        if (Q(s, a) < Q(s, mu[static_cast<std::size_t>(s)])) {
          mu[static_cast<std::size_t>(s)] = a;
          changed = true;
        }
    if (!changed) return Q;
  }
}

// E_{s'|i}[Q(s', a')] for the pair i = sa(s, a).
Rational expect(const QCmdp& m, const QMat& Q, Index i, Index a2) {
  Rational e = 0;
  for (const auto& [s2, p] : m.P[static_cast<std::size_t>(i)]) e += p * Q(s2, a2);
  return e;
}

// The fixed point of eq. 66's operator as printed exactly: it is the Bellman equation of
// an MDP on the pairs (s, a) whose action a' moves to (s', a') with probability
// P(s'|s, a), so policy iteration on the choice nu(s, a) = a' from the choice greedy for
// `start` ends at it (a dense S A x S A solve per round).
QMat literal_fixed_point(const QCmdp& m, const QMat& start) {
  const Index S = m.S, A = m.A, n = S * A;
  std::vector<Index> nu(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i)
    for (Index a2 = 1; a2 < A; ++a2)
      if (expect(m, start, i, a2) < expect(m, start, i, nu[static_cast<std::size_t>(i)]))
        nu[static_cast<std::size_t>(i)] = a2;
  QMat Q(S, A);
  for (;;) {
    QMat M(n, n), B(n, 1);
    for (Index i = 0; i < n; ++i) {
      M(i, i) += 1;
      B(i, 0) = m.C(i / A, i % A);
      for (const auto& [s2, p] : m.P[static_cast<std::size_t>(i)])
        M(i, s2 * A + nu[static_cast<std::size_t>(i)]) -= m.gamma * p;
    }
    const QMat X = solve(M, B);
    for (Index i = 0; i < n; ++i) Q(i / A, i % A) = X(i, 0);
    bool changed = false;
    for (Index i = 0; i < n; ++i)
      for (Index a2 = 0; a2 < A; ++a2)
        if (expect(m, Q, i, a2) < expect(m, Q, i, nu[static_cast<std::size_t>(i)])) {
          nu[static_cast<std::size_t>(i)] = a2;
          changed = true;
        }
    if (!changed) return Q;
  }
}

// max |X - Y| over the entries.
Rational max_distance(const QMat& X, const QMat& Y) {
  Rational d = 0;
  for (Index s = 0; s < X.rows(); ++s)
    for (Index a = 0; a < X.cols(); ++a) d = std::max(d, Rational(abs(X(s, a) - Y(s, a))));
  return d;
}

// Pairs of the MDP on pairs beyond which theorem3 literal's exact solve is not tried.
constexpr Index kExactLiteralPairs = 256;

// theorem3 literal: ||Q_lit - Q*_C||_inf for the fixed points of eq. 66's operator as
// printed (T_lit Q = c^E + g min_a' E_s'[Q(s', a')]) and of Bellman's (T* Q = c^E + g
// E_s'[min_a' Q(s', a')]). Both are g-contractions in the sup norm, so for the double
// solutions Q^ the exact residual bounds the error: ||Q - Q^|| <= ||T Q^ - Q^|| / (1-g),
// and the gap is enclosed by |Q^_lit - Q^*| plus both radii. When that enclosure contains
// 0 (a gap of 0 needs an exact answer) and the model is small, both fixed points are
// solved exactly instead.
Certificate literal_eq66(const QInstance& q, const Instance& x) {
  const QCmdp& m = q.m;
  const Index S = m.S, A = m.A;
  const cmdp::OptimalSolution star = cmdp::min_cost(x.model);
  const double scale = std::max(1.0, star.Q.cwiseAbs().maxCoeff());
  double bound = 0;
  const QMat lit = to_rational(literal_eq66_fixed_point(x.model, 1e-12 * scale, bound));
  const QMat opt = to_rational(star.Q);
  Rational r_lit = 0, r_opt = 0;
  for (Index s = 0; s < S; ++s)
    for (Index a = 0; a < A; ++a) {
      const Index i = m.sa(s, a);
      Rational best = expect(m, lit, i, 0), next = 0;
      for (Index a2 = 1; a2 < A; ++a2) best = std::min(best, expect(m, lit, i, a2));
      for (const auto& [s2, p] : m.P[static_cast<std::size_t>(i)]) {
        Rational low = opt(s2, 0);
        for (Index a2 = 1; a2 < A; ++a2) low = std::min(low, opt(s2, a2));
        next += p * low;
      }
      r_lit = std::max(r_lit, Rational(abs(m.C(s, a) + m.gamma * best - lit(s, a))));
      r_opt = std::max(r_opt, Rational(abs(m.C(s, a) + m.gamma * next - opt(s, a))));
    }
  const Rational radius = (r_lit + r_opt) / (1 - m.gamma);
  const Rational gap = max_distance(lit, opt);
  Certificate c = enclosed({-(gap + radius), -std::max(Rational(0), gap - radius)},
                           "||Q_lit - Q*_C||_inf enclosed by the double fixed points' residuals");
  if (c.verdict != Certified::kUndecided || S * A > kExactLiteralPairs) return c;
  const QMat exact_opt = min_cost_q(q, x);
  return decided(-max_distance(literal_fixed_point(m, exact_opt), exact_opt),
                 "||Q_lit - Q*_C||_inf, both fixed points solved and verified exactly");
}

}  // namespace

bool certifiable(const Check& check, std::size_t variant, std::string* why) {
  const bool run = check.name == "lemma2" || (check.name == "theorem3" && variant != 2);
  if (run && why != nullptr)
    *why = check.name + " " + check.variants.at(variant).name +
           " is a statistic of a learning run with sampled updates, not an exact quantity";
  return !run && check.available;
}

Certificate certify(const Instance& x, const Check& check, std::size_t variant) {
  std::string why;
  if (!certifiable(check, variant, &why)) throw InputError("--certify", why);
  const QInstance q = exact_instance(x);
  Certificate c;
  if (check.name == "pdl")
    c = pdl(q, variant);
  else if (check.name == "lemma1" || check.name == "lemma4")
    c = lemma1_or_4(q, check.name == "lemma4");
  else if (check.name == "ci_bounds")
    c = ci_bounds(q, variant);
  else if (check.name == "theorem1")
    c = theorem1(q, variant);
  else if (uses_problem9(check))
    c = problem9_bound(q, x, problem9_form(check, variant));
  else if (check.name == "theorem3")
    c = literal_eq66(q, x);
  else
    throw InputError("--certify", "no certificate for check " + check.name);
  if (!uses_problem9(check)) c.recomputed = c.slack;
  c.row_change = q.change;
  return c;
}

Json to_json(const Certificate& c) {
  Json j;
  j["verdict"] = std::string(name_of(c.verdict));
  if (c.verdict != Certified::kNotApplicable) {
    j["slack_lo"] = round_down(c.slack.lo);
    j["slack_hi"] = round_up(c.slack.hi);
    j["slack_width"] = round_up(c.slack.width());
    // The exact endpoints where they are short enough to read.
    const std::string lo = to_string(c.slack.lo), hi = to_string(c.slack.hi);
    if (lo.size() <= 200) j["slack_lo_exact"] = lo;
    if (hi.size() <= 200) j["slack_hi_exact"] = hi;
  }
  if (!c.note.empty()) j["note"] = c.note;
  j["row_change"] = c.row_change;
  return j;
}

}  // namespace mice::proofs
