#include "proofs_check/bound.hpp"

#include <cmath>

#include <fmt/format.h>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/io.hpp"
#include "finite_cmdp/learning/cpo.hpp"
#include "finite_cmdp/learning/episode_intrinsic.hpp"
#include "finite_cmdp/trust_region.hpp"
#include "lib/cost_model/params.hpp"
#include "lib/error.hpp"
#include "proofs_check/exact.hpp"

namespace mice::proofs {

namespace {

// A form from its terms: value, slack against the true J_C(pi_{k+1}), verdict, dominant term.
BoundForm make_form(std::string name, std::string source, std::string statement, bool expected,
                    bool applies, std::string premise, std::vector<BoundTerm> terms,
                    double J_C_next, double tolerance) {
  BoundForm f;
  f.name = std::move(name);
  f.source = std::move(source);
  f.statement = std::move(statement);
  f.expected_to_hold = expected;
  f.applies = applies;
  f.premise = std::move(premise);
  f.terms = std::move(terms);
  f.value = 0.0;
  for (const BoundTerm& t : f.terms) f.value += t.value;
  f.slack = f.value - J_C_next;
  f.holds = f.slack >= -tolerance;
  double largest = -1.0;
  for (std::size_t k = 1; k < f.terms.size(); ++k)
    if (std::abs(f.terms[k].value) > largest) {
      largest = std::abs(f.terms[k].value);
      f.dominant = f.terms[k].name;
    }
  return f;
}

}  // namespace

bool UpdateBound::holds() const { return failures().empty(); }

std::vector<const BoundForm*> UpdateBound::failures() const {
  std::vector<const BoundForm*> out;
  for (const BoundForm& f : forms)
    if (f.expected_to_hold && f.applies && !f.holds) out.push_back(&f);
  return out;
}

UpdateBound check_update(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                         const cmdp::Policy& pi_next, const RowMat& intrinsic, double delta) {
  // The inputs as an instance of the checks (validated there: sizes, simplex rows).
  Instance x;
  x.id = "update";
  x.model = model;
  x.pi = pi_k;
  x.pi_next = pi_next;
  x.intrinsic = intrinsic;
  x.delta = delta;
  if (!(std::isfinite(delta) && delta > 0))
    throw InputError("--delta", fmt::format("must be a positive number, got {}", delta));
  const auto require_shape = [&](const RowMat& t, const char* flag, const char* what) {
    if (t.rows() != model.num_states || t.cols() != model.num_actions)
      throw InputError(
          flag, fmt::format("{} is {} x {}, the model has {} states x {} actions", what, t.rows(),
                            t.cols(), model.num_states, model.num_actions));
  };
  require_shape(pi_k, "--from", "policy");
  require_shape(pi_next, "--to", "policy");
  require_shape(intrinsic, "--intrinsic", "table");
  cmdp::validate_policy(model, pi_k, "--from");
  cmdp::validate_policy(model, pi_next, "--to");
  for (Index s = 0; s < intrinsic.rows(); ++s)
    for (Index a = 0; a < intrinsic.cols(); ++a)
      if (!(std::isfinite(intrinsic(s, a)) && intrinsic(s, a) >= 0))
        throw InputError(fmt::format("--intrinsic[{}][{}]", s, a),
                         fmt::format("c^I must be a finite number >= 0, got {}", intrinsic(s, a)));
  validate(x, "update");
  const Exact e = solve_exact(x);

  // The exact quantities.
  UpdateBound b;
  const double g = model.gamma;
  b.gamma = g;
  b.threshold = model.threshold;
  b.delta = delta;
  b.J_R_k = e.pi.J_R;
  b.J_R_next = e.next.J_R;
  b.J_C_k = e.pi.J_C;
  b.J_C_next = e.next.J_C;
  const Vec& d_k = e.pi.occupancy;
  const Vec kl = kl_divergence(pi_next, pi_k);
  const Vec tv = total_variation(pi_next, pi_k);
  b.kl_mean = mean_over_occupancy(d_k, kl);
  b.kl_max = kl.maxCoeff();
  b.tv_mean = mean_over_occupancy(d_k, tv);
  b.tv_max = tv.maxCoeff();
  const Vec adv_c = cmdp::policy_average(pi_next, e.pi.A_C);  // E_{a~pi_{k+1}} A_C^{pi_k}
  b.eps_C_k = adv_c.cwiseAbs().maxCoeff();
  b.eps_C_next = cmdp::policy_average(pi_next, e.next.A_C).cwiseAbs().maxCoeff();
  const Vec adv_ei = cmdp::policy_average(pi_next, e.A_EI);
  b.eps_EI = adv_ei.cwiseAbs().maxCoeff();
  b.linearized_cpo = b.J_C_k + d_k.dot(adv_c) / (1 - g);
  b.linearized_mice = b.J_C_k + d_k.dot(adv_ei) / (1 - g);
  b.I_trajectory = model.rho.dot(e.VI_next);
  b.I_proof = d_k.dot(cmdp::policy_average(pi_next, intrinsic)) / (1 - g);
  b.residual = e.residual;
  b.tolerance = occupancy_tolerance(x, e);
  b.update_tolerance = update_tolerance(x, e);
  // Premises, with the feasibility tolerance of problem 9's solver.
  const double feas = cmdp::TrustRegionParams{}.feasibility_tolerance + b.tolerance;
  b.in_trust_region = b.kl_mean <= delta + cmdp::TrustRegionParams{}.feasibility_tolerance;
  b.feasible_cpo = b.in_trust_region && b.linearized_cpo <= b.threshold + feas;
  b.feasible_mice = b.in_trust_region && b.linearized_mice <= b.threshold + feas;

  // The trust-region terms: sqrt(2 delta) g eps / (1-g)^2 (Pinsker and Jensen, eq. 62-64)
  // and the printed sqrt(2 delta g) eps / (1-g)^2 (eq. 15 / 58).
  const double q = (1 - g) * (1 - g);
  const double tr_k = std::sqrt(2 * delta) * g * b.eps_C_k / q;
  const double tr_printed_k = std::sqrt(2 * delta * g) * b.eps_C_k / q;
  const double tr_printed_next = std::sqrt(2 * delta * g) * b.eps_C_next / q;
  const std::string in9 = "pi_{k+1} feasible for problem 9 (mean KL <= delta, eq. 9 <= d)";
  const std::string in_cpo =
      "pi_{k+1} feasible for CPO's problem (mean KL <= delta, "
      "J_C(pi_k) + E[A_C]/(1-g) <= d)";
  // A-priori forms compare exact values (occupancy tolerance); the forms about an update of
  // problem 9 add its solver's feasibility tolerance, the rule `mice prove` uses.
  const double J = b.J_C_next, tol = b.tolerance, tol_update = b.update_tolerance;
  const double lin_c = b.linearized_cpo - b.J_C_k;

  // A-priori bounds (any update): CPO's Corollary 2 with the TV terms, and with the
  // update's own mean KL through Pinsker and Jensen.
  b.forms.push_back(
      make_form("cpo_tv", "Achiam et al. 2017, Corollary 2",
                "J_C(pi_k) + 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[A_C^{pi_k} + 2 g eps_C / (1-g) D_TV]",
                true, true, "",
                {{"J_C(pi_k)", b.J_C_k},
                 {"linear term", lin_c},
                 {"TV term", 2 * g * b.eps_C_k * b.tv_mean / q}},
                J, tol));
  b.forms.push_back(make_form("cpo_kl", "Achiam et al. 2017, Corollary 2 with Pinsker and Jensen",
                              "J_C(pi_k) + 1/(1-g) E[A_C^{pi_k}] + sqrt(2 KL) g eps_C / (1-g)^2, "
                              "KL the update's mean KL",
                              true, true, "",
                              {{"J_C(pi_k)", b.J_C_k},
                               {"linear term", lin_c},
                               {"KL term", std::sqrt(2 * b.kl_mean) * g * b.eps_C_k / q}},
                              J, tol));
  // The bound of a CPO step (Achiam et al. 2017, Proposition 1; paper eq. 70).
  b.forms.push_back(make_form("cpo_bound", "paper eq. 70 (Achiam et al. 2017, Proposition 1)",
                              "d + sqrt(2 delta) g eps_C / (1-g)^2", true, b.feasible_cpo, in_cpo,
                              {{"d", b.threshold}, {"trust region", tr_k}}, J, tol_update));
  // Theorem 2 of the paper: as printed in the main text and in the appendix, and the
  // form its proof supports (docs/theory.md, theorem2).
  b.forms.push_back(
      make_form("eq15", "paper eq. 15 (Theorem 2, main text)",
                "d - I + sqrt(2 delta g) eps_C / (1-g)^2, eps_C from A_C^{pi_k}, I over pi_{k+1}'s "
                "trajectories",
                false, b.feasible_mice, in9,
                {{"d", b.threshold}, {"-I", -b.I_trajectory}, {"trust region", tr_printed_k}}, J,
                tol_update));
  b.forms.push_back(
      make_form("eq58", "paper eq. 58 (Theorem 2, appendix)",
                "d - I + sqrt(2 delta g) eps_C / (1-g)^2, eps_C from A_C^{pi_{k+1}} (= 0)", false,
                b.feasible_mice, in9,
                {{"d", b.threshold}, {"-I", -b.I_trajectory}, {"trust region", tr_printed_next}}, J,
                tol_update));
  b.forms.push_back(make_form(
      "proof_supported", "paper eq. 59-64 (CPO's Corollary 2, eq. 61, Pinsker and Jensen)",
      "d - 1/(1-g) E_{d^{pi_k}, pi_{k+1}}[c^I] + sqrt(2 delta) g eps_C / (1-g)^2, eps_C from "
      "A_C^{pi_k}",
      true, b.feasible_mice, in9,
      {{"d", b.threshold}, {"-I (eq. 61)", -b.I_proof}, {"trust region", tr_k}}, J, tol_update));
  return b;
}

Json to_json(const UpdateBound& b) {
  // Numbers through json_number (inf and NaN stay apart); a form whose premise fails has
  // "holds": null, since it states nothing there.
  const auto num = [](double v) { return json_number(v); };
  Json forms = Json::array();
  for (const BoundForm& f : b.forms) {
    Json terms = Json::object();
    for (const BoundTerm& t : f.terms) terms[t.name] = num(t.value);
    forms.push_back({{"name", f.name},
                     {"source", f.source},
                     {"statement", f.statement},
                     {"expected_to_hold", f.expected_to_hold},
                     {"applies", f.applies},
                     {"premise", f.premise},
                     {"terms", terms},
                     {"bound", num(f.value)},
                     {"slack", num(f.slack)},
                     {"holds", f.applies ? Json(f.holds) : Json(nullptr)},
                     {"dominant_term", f.dominant}});
  }
  return {{"gamma", num(b.gamma)},
          {"threshold", num(b.threshold)},
          {"delta", num(b.delta)},
          {"J_R_k", num(b.J_R_k)},
          {"J_R_next", num(b.J_R_next)},
          {"J_C_k", num(b.J_C_k)},
          {"J_C_next", num(b.J_C_next)},
          {"kl_mean", num(b.kl_mean)},
          {"kl_max", num(b.kl_max)},
          {"tv_mean", num(b.tv_mean)},
          {"tv_max", num(b.tv_max)},
          {"eps_C_k", num(b.eps_C_k)},
          {"eps_C_next", num(b.eps_C_next)},
          {"eps_EI", num(b.eps_EI)},
          {"linearized_cpo", num(b.linearized_cpo)},
          {"linearized_mice", num(b.linearized_mice)},
          {"I_trajectory", num(b.I_trajectory)},
          {"I_proof", num(b.I_proof)},
          {"in_trust_region", b.in_trust_region},
          {"feasible_cpo", b.feasible_cpo},
          {"feasible_mice", b.feasible_mice},
          {"tolerance", num(b.tolerance)},
          {"update_tolerance", num(b.update_tolerance)},
          {"residual", num(b.residual)},
          {"holds", b.holds()},
          {"forms", forms}};
}

cmdp::Policy cpo_update(const cmdp::Cmdp& model, const cmdp::Policy& pi_k, const RowMat& intrinsic,
                        double delta, std::string* case_name, bool* fallback) {
  if (!(std::isfinite(delta) && delta > 0))
    throw InputError("--delta", fmt::format("must be a positive number, got {}", delta));
  const cmdp::Evaluation ev = cmdp::evaluate(model, pi_k);
  cmdp::TabularCpoParams p;
  p.target_kl = delta;
  p.exploration_floor = 0.0;
  const cmdp::CpoStep step = cmdp::cpo_step(
      pi_k, {ev.occupancy, ev.A_R, ev.A_C + intrinsic, ev.J_C, model.gamma, model.threshold}, p);
  if (case_name != nullptr) *case_name = name_of(step.kind);
  if (fallback != nullptr) *fallback = step.fallback;
  return step.pi;
}

cmdp::TrustRegionCertificate problem9_certificate(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                                                  const cmdp::Policy& pi_next,
                                                  const RowMat& intrinsic, double delta) {
  const cmdp::Evaluation ev = cmdp::evaluate(model, pi_k);
  const cmdp::TrustRegionProblem p{pi_k,   ev.occupancy, ev.A_R,          ev.A_C + intrinsic,
                                   ev.J_C, model.gamma,  model.threshold, delta};
  return cmdp::certify_trust_region(p, pi_next);
}

RowMat sampled_intrinsic(const cmdp::Cmdp& model, const cmdp::Policy& pi_k,
                         const std::vector<std::string>& cost_keys, Index episodes,
                         std::uint64_t seed) {
  cost::CostModelParams params;
  for (const std::string& kv : cost_keys) cost::apply_assignment(params, kv);
  cost::validate(params);
  if (params.variant != cost::Variant::Paper)
    throw InputError("--cost", "the tabular cost model is the paper variant (variant=paper)");
  if (episodes < 1) throw InputError("--episodes", "must be >= 1");
  cmdp::validate_policy(model, pi_k, "--from");
  // Episodes of pi_k, the memory and eq. 3, then the mean c^I per (s, a).
  cmdp::EpisodeSampler sampler(model, seed);
  cmdp::EpisodeBatch batch;
  cmdp::SamplingParams sampling;
  sampling.episodes = episodes;
  sampler.sample(pi_k, sampling, batch);
  cmdp::EpisodeIntrinsic mice(model, params);
  std::vector<double> per_step;
  mice.process(batch, model.threshold, 0.0, per_step);
  cmdp::Estimate est;
  cmdp::estimate(model, pi_k, batch, &per_step, est);
  return est.intrinsic;
}

RowMat load_intrinsic(const cmdp::Cmdp& model, const std::string& path) {
  const Json j = read_json_file(path);
  if (!j.is_object() || !j.contains("intrinsic"))
    throw InputError(path,
                     "expected a JSON object with the field \"intrinsic\" (S rows of A numbers)");
  const RowMat t = cmdp::table_from_json(j.at("intrinsic"), model.num_states, model.num_actions,
                                         path + ": intrinsic");
  for (Index s = 0; s < t.rows(); ++s)
    for (Index a = 0; a < t.cols(); ++a)
      if (!(t(s, a) >= 0))
        throw InputError(fmt::format("{}: intrinsic[{}][{}]", path, s, a),
                         fmt::format("c^I must be >= 0, got {}", t(s, a)));
  return t;
}

}  // namespace mice::proofs
