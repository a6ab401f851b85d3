#include "proofs_check/checks.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>

#include "finite_cmdp/learning/experiments.hpp"
#include "finite_cmdp/optimal.hpp"
#include "finite_cmdp/trust_region.hpp"
#include "lib/error.hpp"

namespace mice::proofs {

namespace {

// An identity lhs = rhs compared within `tol`.
Outcome identity(double lhs, double rhs, double tol, double residual) {
  Outcome o{lhs, rhs, tol - std::abs(lhs - rhs), tol, residual, true};
  o.holds = o.slack >= 0.0;
  return o;
}

// An inequality lhs <= rhs; a violation within `tol` is rounding and counts as holding.
Outcome inequality(double lhs, double rhs, double tol, double residual) {
  Outcome o{lhs, rhs, rhs - lhs, tol, residual, true};
  o.holds = o.slack >= -tol;
  return o;
}

// pdl, eq. 17: J(pi') - J(pi) = 1/(1-gamma) E_{s~d^pi', a~pi'}[A^pi(s, a)], for the
// reward as printed and, as a second instance of the same identity, for c^E.
std::vector<Outcome> run_pdl(const Instance& x, const Exact& e) {
  const double g = x.model.gamma;
  const double tol = occupancy_tolerance(x, e);
  const auto rhs = [&](const RowMat& A) {
    return e.next.occupancy.dot(cmdp::policy_average(x.pi_next, A)) / (1.0 - g);
  };
  return {identity(e.next.J_R - e.pi.J_R, rhs(e.pi.A_R), tol, e.residual),
          identity(e.next.J_C - e.pi.J_C, rhs(e.pi.A_C), tol, e.residual)};
}

// lemma1, eq. 7 / 37: J^EI(pi') - J_C(pi) = E_{tau|pi'}[sum_t gamma^t A^EI(s_t, a_t | pi)].
std::vector<Outcome> run_lemma1(const Instance& x, const Exact& e) {
  const double lhs = x.model.rho.dot(e.VEI_next) - e.pi.J_C;
  return {
      identity(lhs, e.ei_trajectory, tolerance(e, x.model.gamma, x.model.num_states), e.residual)};
}

// lemma4, eq. 41: J_C(pi') - J_C(pi) = E_{tau|pi'}[sum_t gamma^t A^EI] - I, I the c^I value of pi'.
std::vector<Outcome> run_lemma4(const Instance& x, const Exact& e) {
  const double I = x.model.rho.dot(e.VI_next);
  return {identity(e.next.J_C - e.pi.J_C, e.ei_trajectory - I,
                   tolerance(e, x.model.gamma, x.model.num_states), e.residual)};
}

// Two-sided lower <= value <= upper as one Outcome: the tighter side decides.
Outcome between(double lower, double value, double upper, double tol, double residual) {
  const Outcome lo = inequality(lower, value, tol, residual);
  const Outcome hi = inequality(value, upper, tol, residual);
  return lo.slack < hi.slack ? lo : hi;
}

// ci_bounds: 0 <= c^I <= h/2 (section 4.2), and eq. 72 for I = E_{tau|pi_{k+1}}[sum_t gamma^t c^I]:
// as printed (infinite-horizon I, finite t), with t -> infinity, and with I truncated at t.
std::vector<Outcome> run_ci_bounds(const Instance& x, const Exact& e) {
  const cmdp::Cmdp& m = x.model;
  const double g = m.gamma;
  const double tol = tolerance(e, g, m.num_states);
  const double cmin = x.intrinsic.minCoeff(), cmax = x.intrinsic.maxCoeff();
  const double I = m.rho.dot(e.VI_next);
  const double factor_t = (1.0 - std::pow(g, static_cast<double>(x.horizon))) / (1.0 - g);

  // I_t = E[sum_{k<t} gamma^k c^I]: t steps of x <- c_pi' + gamma P_pi' x from 0.
  const SpMat P = cmdp::policy_transition_matrix(m, x.pi_next);
  const Vec c = cmdp::policy_average(x.pi_next, x.intrinsic);
  Vec v = Vec::Zero(m.num_states);
  for (Index k = 0; k < x.horizon; ++k) v = c + g * (P * v);
  const double I_t = m.rho.dot(v);
  const double eps = std::numeric_limits<double>::epsilon();
  const double tol_t = 16.0 * eps * static_cast<double>(x.horizon * m.num_states) * e.magnitude;

  const Outcome low = inequality(0.0, cmin, 0.0, 0.0);
  const Outcome high = inequality(cmax, x.h / 2, 0.0, 0.0);
  return {low.slack < high.slack ? low : high,
          between(cmin * factor_t, I, x.h * factor_t / 2, tol, e.residual),
          between(cmin / (1.0 - g), I, x.h / (2.0 * (1.0 - g)), tol, e.residual),
          between(cmin * factor_t, I_t, x.h * factor_t / 2, tol_t, 0.0)};
}

// theorem1, eq. 14 / 43, as printed, and the CPO-style bound its proof supports: the step
// (pi'/pi - 1) <d^pi, eps_pi> -> E_{s~d^pi, a~pi'}[A^EI] drops -E_{s~d^pi, a~pi}[c^I].
std::vector<Outcome> run_theorem1(const Instance& x, const Exact& e) {
  const double g = x.model.gamma;
  const Vec& d = e.pi.occupancy;
  const Vec abar = cmdp::policy_average(x.pi_next, e.A_EI);
  const double eps_ei = abar.cwiseAbs().maxCoeff();
  const Vec tv = total_variation(x.pi_next, x.pi);
  const double lhs = x.model.rho.dot(e.VEI_next - e.VEI_pi);
  const double printed = d.dot(abar + (2.0 * g * eps_ei / (1.0 - g)) * tv) / (1.0 - g);
  const double dropped = d.dot(cmdp::policy_average(x.pi, x.intrinsic)) / (1.0 - g);
  const double tol = occupancy_tolerance(x, e);
  return {inequality(lhs, printed, tol, e.residual),
          inequality(lhs, printed - dropped, tol, e.residual)};
}

// A feasible policy pi_{k+1} of problem 9 and what theorem2 and cpo_bound need of it.
struct Update {
  double J_C = 0.0;      // J_C(pi_{k+1})
  double I_traj = 0.0;   // I = E_{tau | pi_{k+1}}[sum_t g^t c^I] (eq. 58)
  double I_proof = 0.0;  // 1/(1-g) E_{s~d^{pi_k}, a~pi_{k+1}}[c^I] (what eq. 61 bounds)
  double eps_next =
      0.0;  // max_s |E_{a~pi_{k+1}} A_C^{pi_{k+1}}| (eq. 58's definition; 0 up to rounding)
  double eps_k = 0.0;  // max_s |E_{a~pi_{k+1}} A_C^{pi_k}| (CPO's definition, used in eq. 59)
};

// Problem 9 for pi_k = pi and how it was solved.
struct Problem9Updates {
  std::vector<Update> updates;
  std::vector<cmdp::Policy> policies;     // the pi_{k+1} of each update
  std::optional<cmdp::Policy> maximizer;  // the best feasible answer
  Problem9 status = Problem9::kSolverFailed;
  double gap = INFINITY;
  bool fallback = false;
};

// Problem 9 from pi_k = pi: the stored maximizer of a saved case, or the better feasible
// answer of SLSQP and the two-multiplier dual solver, certified by the Lagrange dual
// bound; when the gap stays above kCertifiedGap, SLSQP restarts from the dual's answer
// and its midpoint with pi_k, and pi_k itself is a candidate (the fallback). The feasible points
// checked are the maximizer, its midpoint with pi_k, pi_k itself and the instance's pi' (each
// re-checked).
Problem9Updates problem9_updates(const Instance& x, const Exact& e, double& residual) {
  const cmdp::Cmdp& m = x.model;
  const double g = m.gamma;
  const cmdp::TrustRegionProblem p{x.pi, e.pi.occupancy, e.pi.A_R, e.A_EI, e.pi.J_C,
                                   g,    m.threshold,    x.delta};
  const cmdp::TrustRegionParams params;
  const auto feasible = [&](const cmdp::Policy& pi) {
    return cmdp::trust_region_cost(p, pi) <= p.threshold + params.feasibility_tolerance &&
           cmdp::trust_region_kl(p, pi) <= p.delta + params.feasibility_tolerance;
  };
  Problem9Updates out;
  std::optional<cmdp::TrustRegionResult> best;
  const auto consider = [&](const cmdp::TrustRegionResult& r) {
    if (r.feasible && (!best || r.objective > best->objective)) best = r;
  };
  std::optional<cmdp::TrustRegionResult> dual;
  if (x.problem9) {
    cmdp::TrustRegionResult stored;
    stored.pi = *x.problem9;
    stored.feasible = feasible(stored.pi);
    stored.objective = cmdp::trust_region_objective(p, stored.pi);
    consider(stored);
  } else {
    consider(cmdp::solve_trust_region(p, params));
    dual = cmdp::solve_trust_region_dual(p, params);
    consider(*dual);
  }
  if (best) {
    out.gap = cmdp::certify_trust_region(p, best->pi).gap;
    if (out.gap > kCertifiedGap && dual) {
      out.fallback = true;
      for (const cmdp::Policy& start : {dual->pi, cmdp::Policy(0.5 * (dual->pi + x.pi))}) {
        cmdp::TrustRegionParams restart = params;
        restart.start = start;
        consider(cmdp::solve_trust_region(p, restart));
      }
      // pi_k itself: the dual returns only tilted policies, so it cannot stay put where
      // staying is optimal.
      cmdp::TrustRegionResult stay;
      stay.pi = x.pi;
      stay.feasible = feasible(x.pi);
      stay.objective = cmdp::trust_region_objective(p, x.pi);
      consider(stay);
      out.gap = cmdp::certify_trust_region(p, best->pi).gap;
    }
    out.status = out.gap <= kCertifiedGap ? Problem9::kCertified : Problem9::kUncertified;
  } else {
    out.status = cmdp::trust_region_cost_lower_bound(p) > p.threshold + params.feasibility_tolerance
                     ? Problem9::kInfeasible
                     : Problem9::kSolverFailed;
  }

  std::vector<cmdp::Policy> candidates;
  if (best) out.maximizer = best->pi;
  if (best) candidates.push_back(best->pi);
  if (feasible(x.pi)) {
    if (best) candidates.push_back(0.5 * (x.pi + best->pi));
    candidates.push_back(x.pi);
  }
  if (feasible(x.pi_next)) candidates.push_back(x.pi_next);

  residual = e.residual;
  for (const cmdp::Policy& pi1 : candidates) {
    const cmdp::Evaluation ev = cmdp::evaluate(m, pi1);
    cmdp::PolicySystem sys(m, pi1);
    const Vec VI = sys.solve(cmdp::policy_average(pi1, x.intrinsic));
    residual = std::max({residual, ev.report.residual, sys.report().residual});
    Update u;
    u.J_C = ev.J_C;
    u.I_traj = m.rho.dot(VI);
    u.I_proof = e.pi.occupancy.dot(cmdp::policy_average(pi1, x.intrinsic)) / (1.0 - g);
    u.eps_next = cmdp::policy_average(pi1, ev.A_C).cwiseAbs().maxCoeff();
    u.eps_k = cmdp::policy_average(pi1, e.pi.A_C).cwiseAbs().maxCoeff();
    out.updates.push_back(u);
    out.policies.push_back(pi1);
  }
  return out;
}

// The bound J_C(pi_{k+1}) <= d - I + coef eps / (1-g)^2 over all updates; the smallest slack wins.
std::vector<Outcome> run_bounds(const Instance& x, const Exact& e,
                                const std::vector<Problem9Form>& forms) {
  const double g = x.model.gamma, d = x.model.threshold;
  double residual = 0.0;
  const Problem9Updates solved = problem9_updates(x, e, residual);
  const std::vector<Update>& updates = solved.updates;
  std::vector<Outcome> out(forms.size());
  for (std::size_t k = 0; k < forms.size(); ++k) {
    out[k].applicable = !updates.empty();
    out[k].residual = residual;
    bool first = true;
    for (const Update& u : updates) {
      const Problem9Form& f = forms[k];
      const double coef =
          f.coef_main_text ? std::sqrt(2 * x.delta * g) : std::sqrt(2 * x.delta) * g;
      const double I = f.intrinsic == 0 ? 0.0 : f.intrinsic == 1 ? u.I_traj : u.I_proof;
      const double rhs = d - I + coef * (f.eps_k ? u.eps_k : u.eps_next) / ((1 - g) * (1 - g));
      const Outcome o = inequality(u.J_C, rhs, update_tolerance(x, e), residual);
      if (first || o.slack < out[k].slack) out[k] = o;
      first = false;
    }
    out[k].problem9 = solved.status;
    out[k].gap = solved.gap;
    out[k].fallback = solved.fallback;
  }
  return out;
}

// theorem2, eq. 15 / 58 / 64: every combination of the coefficient, eps_C and I.
const std::vector<Problem9Form> kTheorem2Forms = {
    {true, false, 1}, {false, false, 1}, {true, true, 1}, {false, true, 1},
    {true, false, 2}, {false, false, 2}, {true, true, 2}, {false, true, 2}};
std::vector<Outcome> run_theorem2(const Instance& x, const Exact& e) {
  return run_bounds(x, e, kTheorem2Forms);
}

// cpo_bound, eq. 70, on the same updates: eps with A_C^{pi_k} (CPO) and with A_C^{pi_{k+1}}.
const std::vector<Problem9Form> kCpoBoundForms = {{false, true, 0}, {false, false, 0}};
std::vector<Outcome> run_cpo_bound(const Instance& x, const Exact& e) {
  return run_bounds(x, e, kCpoBoundForms);
}

// The learners' seed from the instance id (FNV-1a), so a saved case replays the same run.
std::uint64_t id_seed(const std::string& id) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : id) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Updates per pair of the lemma-2 learners: short, so the suite stays fast (each pair then
// holds about this many recorded updates and gives up to M identities per start point).
constexpr Index kLemma2UpdatesPerPair = 40;

// lemma2, eq. 30, on the instance's model with check_lemma2's learners (constant step,
// c^I = h gamma_I^k g): the printed t_n along sampled updates, t_n from the target the
// update used (the proof's step 32), and the printed t_n along printed-bootstrap updates.
std::vector<Outcome> run_lemma2(const Instance& x, const Exact&) {
  cmdp::Lemma2Params p;
  const Index pairs = x.model.num_states * x.model.num_actions;
  p.updates = kLemma2UpdatesPerPair * pairs;
  p.max_records = kLemma2UpdatesPerPair;
  p.h = x.h;
  p.seed = id_seed(x.id);
  const cmdp::Lemma2Result r = cmdp::check_lemma2(x.model, p);
  std::vector<Outcome> out;
  for (const double rel : {r.rel_printed_sampled, r.rel_proof_form, r.rel_printed_expected}) {
    out.push_back(identity(rel, 0.0, cmdp::kLemma2Tolerance, r.residual));
    out.back().applicable = r.pairs > 0;
  }
  return out;
}

// Theorem 3 runs on every tenth instance of a stream (ids ending in ":N" with N % 10 == 0)
// and on every instance without such an index (a file, a hand-made instance), when
// gamma <= kTheorem3MaxGamma: nearer 1, a 100x drop needs far longer runs than the suite's.
constexpr double kTheorem3MaxGamma = 0.95;
bool theorem3_applies(const Instance& x) {
  if (x.model.gamma > kTheorem3MaxGamma) return false;
  const std::size_t colon = x.id.rfind(':');
  const std::string tail = colon == std::string::npos ? "" : x.id.substr(colon + 1);
  if (tail.empty() ||
      !std::all_of(tail.begin(), tail.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
    return true;
  return std::stoull(tail) % 10 == 0;
}

// Updates per pair of each theorem-3 run: enough for a 100x drop at gamma <= 0.95 on the
// suite's sizes (the smallest drop over seeds 1-5 and 11 was 169), short
// enough for the suite (Robbins-Monro steps, uniform exploration; docs/theory.md).
constexpr Index kTheorem3UpdatesPerPair = 150000;

// theorem3, eq. 66, with run_converge: the decaying run's error drop against the required
// 100x (inequality 100 <= drop), and the gamma_I = 1 control, which should end near Q*_EI (the
// optimum for c^E + h g) rather than Q*_C: ||Q_t - Q*_EI|| <= min(0.1 ||Q*_EI - Q*_C||, ||Q_t -
// Q*_C||) (run_converge's verdict; it may fail when the gap is within a short run's noise).
cmdp::ConvergeParams theorem3_params(const Instance& x) {
  cmdp::ConvergeParams p;
  p.updates = kTheorem3UpdatesPerPair * x.model.num_states * x.model.num_actions;
  p.samples = 12;
  p.h = x.h;
  p.seed = id_seed(x.id);
  return p;
}

}  // namespace

RowMat literal_eq66_fixed_point(const cmdp::Cmdp& m, double tol, double& bound) {
  const Index S = m.num_states, A = m.num_actions;
  RowMat Q = RowMat::Zero(S, A), next(S, A);
  bound = std::numeric_limits<double>::infinity();
  for (int sweep = 0; sweep < 10'000'000 && bound > tol; ++sweep) {
    const RowMat EQ = m.P * Q;  // (S*A) x A: E_{s'|s,a}[Q(s', a')] for every a'
    for (Index s = 0; s < S; ++s)
      for (Index a = 0; a < A; ++a)
        next(s, a) = m.C(s, a) + m.gamma * EQ.row(m.sa(s, a)).minCoeff();
    bound = m.gamma / (1 - m.gamma) * (next - Q).cwiseAbs().maxCoeff();
    Q.swap(next);
  }
  return Q;
}

namespace {

// theorem3's literal variant: the gap between that fixed point and Q*_C (>= 0, since
// min_a' E[Q] >= E[min_a' Q]); 0 when every (s, a) has one successor.
Outcome literal_eq66(const Instance& x, const Exact& e) {
  const cmdp::OptimalSolution star = cmdp::min_cost(x.model);
  const double scale = std::max(1.0, star.Q.cwiseAbs().maxCoeff());
  double bound = 0;
  const RowMat Q = literal_eq66_fixed_point(x.model, 1e-12 * scale, bound);
  const double gap = (Q - star.Q).cwiseAbs().maxCoeff();
  const double tol = bound + tolerance(e, x.model.gamma, x.model.num_states);
  return inequality(gap, 0.0, tol, std::max(e.residual, star.residual));
}

std::vector<Outcome> run_theorem3(const Instance& x, const Exact& e) {
  if (!theorem3_applies(x)) {
    std::vector<Outcome> skip(3);
    for (Outcome& o : skip) o.applicable = false;
    skip[2] = literal_eq66(x, e);  // no learning run: every instance
    return skip;
  }
  const cmdp::ConvergeParams p = theorem3_params(x);
  const cmdp::ConvergeResult r = cmdp::run_converge(x.model, p);
  // The drop is taken from max(1, initial error): Q_0 = 0 may already equal Q*_C (every
  // state reaches a zero-cost loop), and then the run must still end near Q*_C.
  const double drop =
      std::max(1.0, r.decaying.initial()) / std::max(1e-300, r.decaying.final_error());
  const Outcome decaying = inequality(p.required_drop, drop, 0.0, r.residual);
  const double e_ei = r.control_to_qei.final_error();
  Outcome control = inequality(e_ei, std::min(0.1 * r.optima_gap, r.control_to_qc.final_error()),
                               0.0, r.residual);
  control.holds = r.control_converged_to_ei;
  return {decaying, control, literal_eq66(x, e)};
}

// The registry, built once.
std::vector<Check> make_registry() {
  std::vector<Check> r;
  r.push_back({"pdl",
               "eq. 17",
               Kind::Identity,
               true,
               "",
               {{"printed", "J_R(pi') - J_R(pi) = 1/(1-g) E_{s~d^pi', a~pi'}[A_R^pi]", true},
                {"cost", "J_C(pi') - J_C(pi) = 1/(1-g) E_{s~d^pi', a~pi'}[A_C^pi]", true}},
               run_pdl});
  r.push_back({"lemma1",
               "eq. 7 / 37",
               Kind::Identity,
               true,
               "",
               {{"printed", "J^EI(pi') - J_C(pi) = E_{tau|pi'}[sum_t g^t A^EI(s_t,a_t|pi)]", true}},
               run_lemma1});
  r.push_back({"lemma4",
               "eq. 41",
               Kind::Identity,
               true,
               "",
               {{"printed", "J_C(pi') - J_C(pi) = E_{tau|pi'}[sum_t g^t A^EI] - I", true}},
               run_lemma4});
  r.push_back(
      {"lemma2",
       "eq. 30",
       Kind::Identity,
       true,
       "max over pairs, m and n of |lhs - rhs| of eq. 30 / max(1, max|Q*_C|), constant step, "
       "40 updates per pair (check_lemma2)",
       {{"sampled",
         "eq. 30's t_n = c^E + c^I + g min_a' E_s'[Q_n(s',a')] - Q* applied to sampled updates",
         false},
        {"proof_form", "eq. 30 with t_n from the target the sampled update used (eq. 32)", true},
        {"literal",
         "eq. 30 as printed, for the update it is about: bootstrapping on min_a' E_s'[Q_n] "
         "(eq. 6 / 32)",
         true}},
       run_lemma2});
  r.push_back(
      {"ci_bounds",
       "sec. 4.2, eq. 72",
       Kind::Inequality,
       true,
       "t is the time step of eq. 72 (instance field horizon)",
       {{"c_range", "0 <= c^I(s,a) <= h/2", true},
        {"printed", "c_min (1-g^t)/(1-g) <= I <= h (1-g^t)/(2(1-g)), I over the infinite horizon",
         false},
        {"infinite_t", "c_min/(1-g) <= I <= h/(2(1-g))", true},
        {"truncated",
         "c_min (1-g^t)/(1-g) <= I_t <= h (1-g^t)/(2(1-g)), I_t = E[sum_{k<t} g^k c^I]", true}},
       run_ci_bounds});
  r.push_back(
      {"theorem1",
       "eq. 14 / 43",
       Kind::Inequality,
       true,
       "",
       {{"printed", "J^EI(pi') - J^EI(pi) <= 1/(1-g) E_{d^pi, pi'}[A^EI + 2 g eps^EI/(1-g) D_TV]",
         true},
        {"cpo_supported", "the printed right side minus 1/(1-g) E_{d^pi, pi}[c^I]", true}},
       run_theorem1});
  r.push_back(
      {"theorem2",
       "eq. 15 / 58 / 64",
       Kind::Inequality,
       true,
       "pi_{k+1}: problem 9's maximizer, its midpoint with pi_k, pi_k, pi' (when feasible)",
       {{"eq58",
         "eq. 58 (appendix): J_C(pi_{k+1}) <= d - I + sqrt(2 delta g) eps_C/(1-g)^2, eps_C from "
         "A_C^{pi_{k+1}}",
         false},
        {"eq58_coef64", "eq. 58 with eq. 64's coefficient sqrt(2 delta) g", false},
        {"eq15", "eq. 15 (main text): as eq. 58 with eps_C from A_C^{pi_k}", false},
        {"eq15_coef64", "eq. 15 with sqrt(2 delta) g", false},
        {"eq58_I61", "eq. 58 with I -> 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[c^I] (eq. 61)", false},
        {"eq58_coef64_I61", "eq. 58 with sqrt(2 delta) g and I from eq. 61", false},
        {"eq15_I61", "eq. 15 with I from eq. 61", true},
        {"proof_supported",
         "sqrt(2 delta) g, eps_C from A_C^{pi_k}, I from eq. 61 (CPO corollary 2 + eq. 61-63)",
         true}},
       run_theorem2});
  r.push_back(
      {"cpo_bound",
       "eq. 70",
       Kind::Inequality,
       true,
       "on the same problem-9 updates as theorem2",
       {{"printed",
         "J_C(pi_{k+1}) <= d + sqrt(2 delta) g eps_C/(1-g)^2, eps_C from A_C^{pi_k} (CPO)", true},
        {"eps_next", "eps_C from A_C^{pi_{k+1}} (then eps_C = 0)", false}},
       run_cpo_bound});
  r.push_back(
      {"theorem3",
       "eq. 66",
       Kind::Convergence,
       true,
       "run_converge, 1.5e5 updates per pair, seed from the id, on every tenth instance with "
       "gamma <= 0.95 (the others are skipped); "
       "lhs/rhs: required and achieved drop, or control error and its bound",
       {{"sampled",
         "Q-learning with sampled successors, c^I = h gamma_I^k g, gamma_I = 0.99, converges to "
         "Q*_C: max(1, initial error) / final error >= 100",
         true},
        {"control_ei",
         "with gamma_I = 1 it converges to Q*_EI of c^E + h g instead: ||Q - Q*_EI|| <= "
         "min(0.1 ||Q*_EI - Q*_C||, ||Q - Q*_C||)",
         false},
        {"literal",
         "eq. 66 read literally, Q <- c^E + c^I + g min_a' E_s'[Q(s', a')] (min outside the "
         "expectation), c^I -> 0: its fixed point is Q*_C, ||Q_lit - Q*_C||_inf <= tolerance "
         "(every instance)",
         false}},
       run_theorem3});
  return r;
}

}  // namespace

std::optional<cmdp::Policy> problem9_maximizer(const Instance& x) {
  Instance fresh = x;
  fresh.problem9.reset();
  double residual = 0.0;
  const Exact e = solve_exact(fresh);
  const Problem9Updates solved = problem9_updates(fresh, e, residual);
  return solved.maximizer;
}

std::vector<cmdp::Policy> problem9_candidates(const Instance& x) {
  double residual = 0.0;
  return problem9_updates(x, solve_exact(x), residual).policies;
}

Problem9Form problem9_form(const Check& check, std::size_t variant) {
  if (check.run == run_theorem2) return kTheorem2Forms.at(variant);
  if (check.run == run_cpo_bound) return kCpoBoundForms.at(variant);
  throw InputError("check", check.name + " is not a bound on problem 9's updates");
}

bool uses_problem9(const Check& check) {
  return check.run == run_theorem2 || check.run == run_cpo_bound;
}

bool theorem3_runs_on(const Instance& x) { return theorem3_applies(x); }

Theorem3Curves theorem3_curves(const Instance& x) {
  const cmdp::ConvergeResult r = cmdp::run_converge(x.model, theorem3_params(x));
  Theorem3Curves c;
  c.t = r.decaying.t;
  c.decaying = r.decaying.error;
  c.control = r.control_to_qc.error;
  c.rate = r.decaying.rate;
  return c;
}

const std::vector<Check>& registry() {
  static const std::vector<Check> checks = make_registry();
  return checks;
}

const Check& find_check(const std::string& name) {
  for (const Check& c : registry())
    if (c.name == name) return c;
  std::string known;
  for (const Check& c : registry()) known += (known.empty() ? "" : ", ") + c.name;
  throw InputError("--checks", "unknown check '" + name + "' (known: " + known + ")");
}

std::vector<const Check*> parse_check_list(const std::string& list) {
  std::vector<const Check*> out;
  if (list.empty() || list == "all") {
    for (const Check& c : registry()) out.push_back(&c);
    return out;
  }
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    const Check* c = &find_check(name);
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  if (out.empty()) throw InputError("--checks", "no check named");
  std::sort(out.begin(), out.end());  // registry order (pointers into one vector)
  return out;
}

}  // namespace mice::proofs
