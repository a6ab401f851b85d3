// `mice bound`: the worst-case constraint violation of one policy update on a user's own
// finite CMDP, exactly (docs/theory.md "Checking your own update").
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "finite_cmdp/io.hpp"
#include "lib/error.hpp"
#include "lib/table.hpp"
#include "proofs_check/bound.hpp"

namespace mice::app {

namespace {

using namespace mice::proofs;

struct BoundArgs {
  std::string model, from, to, intrinsic, step_out;
  std::vector<std::string> cost;
  Index episodes = 200;
  std::uint64_t seed = 0;
  bool cpo_step = false, json = false;
  double delta = 0.01;
};

int run_bound(const BoundArgs& a) {
  if (a.to.empty() == !a.cpo_step)
    throw InputError("--to", "give exactly one of --to PI_K1 and --cpo-step");
  if (!a.step_out.empty() && !a.cpo_step) throw InputError("--step-out", "only with --cpo-step");
  const cmdp::Cmdp m = cmdp::load_model(a.model);
  const cmdp::Policy pi_k = cmdp::load_policy(m, a.from);
  if (!a.intrinsic.empty() && !a.cost.empty())
    throw InputError("--cost",
                     "give c^I either as a table (--intrinsic) or from the cost model "
                     "(--cost), not both");
  const RowMat ci = !a.intrinsic.empty() ? load_intrinsic(m, a.intrinsic)
                    : !a.cost.empty()    ? sampled_intrinsic(m, pi_k, a.cost, a.episodes, a.seed)
                                         : RowMat::Zero(m.num_states, m.num_actions);
  std::string step_case;
  bool fallback = false;
  const cmdp::Policy pi_next = a.cpo_step ? cpo_update(m, pi_k, ci, a.delta, &step_case, &fallback)
                                          : cmdp::load_policy(m, a.to);
  const UpdateBound b = check_update(m, pi_k, pi_next, ci, a.delta);
  // A step that solved problem 9 (not CPO's recovery) carries its certificate.
  const bool solved = a.cpo_step && step_case != "infeasible";
  const cmdp::TrustRegionCertificate cert =
      solved ? problem9_certificate(m, pi_k, pi_next, ci, a.delta) : cmdp::TrustRegionCertificate{};
  if (!a.step_out.empty())
    write_file_atomic(a.step_out, cmdp::policy_to_json(pi_next).dump(2) + "\n");

  if (a.json) {
    Json j = to_json(b);
    if (a.cpo_step) j["cpo_step"] = step_case;
    if (solved)
      j["problem9"] = {{"duality_gap", json_number(cert.gap)},
                       {"kkt_residual", json_number(cert.kkt_residual)},
                       {"uncertified_solver_answer_replaced", fallback}};
    if (!a.step_out.empty()) j["step_out"] = a.step_out;
    std::cout << j.dump(2) << "\n";
  } else {
    Report r;
    r.add("J_C(pi_k)", b.J_C_k)
        .add("J_C(pi_k+1)", b.J_C_next)
        .add("J_R(pi_k), J_R(pi_k+1)", fmt_g(b.J_R_k, 8) + ", " + fmt_g(b.J_R_next, 8))
        .add("d, gamma, delta",
             fmt_g(b.threshold, 8) + ", " + fmt_g(b.gamma, 6) + ", " + fmt_g(b.delta, 6))
        .add("KL mean (d^pi_k), max", fmt_g(b.kl_mean, 6) + ", " + fmt_g(b.kl_max, 6))
        .add("TV mean (d^pi_k), max", fmt_g(b.tv_mean, 6) + ", " + fmt_g(b.tv_max, 6))
        .add("eps_C (A_C^pi_k)", b.eps_C_k)
        .add("eps_C (A_C^pi_k+1)", b.eps_C_next)
        .add("eps^EI", b.eps_EI)
        .add("linearized cost, CPO", b.linearized_cpo)
        .add("linearized cost, eq. 9", b.linearized_mice)
        .add("I (trajectories)", b.I_trajectory)
        .add("I (eq. 61)", b.I_proof)
        .add("feasible: CPO, problem 9",
             std::string(b.feasible_cpo ? "yes" : "no") + ", " + (b.feasible_mice ? "yes" : "no"))
        .add("tolerance, of problem 9's forms",
             fmt_g(b.tolerance, 3) + ", " + fmt_g(b.update_tolerance, 3));
    if (a.cpo_step) r.add("CPO step", step_case);
    if (solved)
      r.add("problem 9: gap, KKT residual",
            fmt_g(cert.gap, 3) + ", " + fmt_g(cert.kkt_residual, 3) +
                (fallback ? " (the solver's answer was uncertified; this is the best of the "
                            "dual, SLSQP and pi_k)"
                          : ""));
    if (!a.step_out.empty()) r.add("pi_k+1 written to", a.step_out);
    r.print(false);
    TextTable t(
        {"form", "source", "bound", "slack", "dominant term", "expected", "applies", "verdict"});
    for (const BoundForm& f : b.forms)
      t.add_row({f.name, f.source, fmt_g(f.value, 10), fmt_g(f.slack, 4), f.dominant,
                 f.expected_to_hold ? "holds" : "may fail", f.applies ? "yes" : "no (premise)",
                 !f.applies ? "-"
                 : f.holds  ? "holds"
                            : "EXCEEDED"});
    std::cout << "\n";
    t.print(std::cout);
  }
  // Exit 1 when a form that must hold is exceeded.
  for (const BoundForm* f : b.failures())
    std::cerr << "mice bound: J_C(pi_k+1) = " << fmt_g(b.J_C_next, 12) << " exceeds " << f->name
              << " (" << f->source << ") = " << fmt_g(f->value, 12) << "\n";
  return b.holds() ? 0 : 1;
}

}  // namespace

void add_bound_command(CLI::App& root, Action& action) {
  auto a = std::make_shared<BoundArgs>();
  CLI::App* cmd = root.add_subcommand(
      "bound",
      "worst-case constraint violation of an update pi_k -> pi_k+1 on your CMDP: exact J_C, "
      "KL/TV, epsilons, Theorem 2 (eq. 15, 58, proof-supported) and CPO's bounds");
  cmd->add_option("model", a->model, "model file (mice-cmdp JSON; its threshold is d)")->required();
  cmd->add_option("--from", a->from, "policy file of pi_k")->required();
  cmd->add_option("--to", a->to, "policy file of pi_k+1");
  cmd->add_flag("--cpo-step", a->cpo_step,
                "pi_k+1 = the exact CPO step from pi_k (MICE-CPO with --intrinsic, CPO without; "
                "CPO's recovery when problem 9 is infeasible)");
  cmd->add_option("--step-out", a->step_out, "with --cpo-step: write pi_k+1 to this file");
  cmd->add_option("--intrinsic", a->intrinsic,
                  "JSON file {\"intrinsic\": S rows of A numbers >= 0}: c^I (default 0: CPO)");
  cmd->add_option("--cost", a->cost,
                  "c^I from the MICE cost model on episodes of pi_k: key=value (repeat; e.g. "
                  "h=0.6), docs/cost_model.md");
  add_integer(cmd, "--episodes", a->episodes, Index{1}, Index{100'000'000},
              "with --cost: episodes of pi_k (default 200)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "with --cost: seed of the episodes (default 0)");
  cmd->add_option("--delta", a->delta, "trust-region size delta (default 0.01)");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] { action = [a] { return run_bound(*a); }; });
}

}  // namespace mice::app
