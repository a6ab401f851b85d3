// `mice prove`: the paper's statements checked against exact finite-CMDP solutions
// (docs/theory.md).
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"
#include "proofs_check/certify.hpp"
#include "proofs_check/plots.hpp"
#include "proofs_check/search.hpp"
#include "proofs_check/suite.hpp"

namespace mice::app {

namespace {

using namespace mice::proofs;

struct ProveArgs {
  std::string checks = "all";
  Index instances = 200;
  Index builtin = 20;
  std::uint64_t seed = 1;
  double search = 0.0;
  int threads = 0;
  std::string out, json_file, replay;
  bool rewrite = false;
  std::string certify;         // --certify FILE
  bool certify_saved = false;  // --certify without a file: certify the cases --out saves
};

// The counts of one summary as JSON.
Json counts_json(const VariantSummary& s) {
  Json j;
  j["instances"] = s.instances;
  j["skipped"] = s.skipped;
  j["failures"] = s.failures;
  j["min_slack"] = s.min_slack;
  j["min_instance"] = s.min_id;
  j["max_residual"] = s.max_residual;
  if (uses_problem9(*s.check))
    j["problem9"] = {{"certified", s.problem9_certified},
                     {"not_certified", s.problem9_uncertified},
                     {"infeasible_certified", s.problem9_infeasible},
                     {"solver_failed", s.problem9_solver_failed},
                     {"fallbacks", s.problem9_fallbacks},
                     {"max_gap", s.problem9_max_gap}};
  return j;
}

// The same as JSON: one object per variant, with the search's counts under "searched"
// (or the reason the check was not searched) when a search ran.
Json summaries_json(const std::vector<VariantSummary>& summaries,
                    const std::vector<VariantSummary>& searched) {
  Json rows = Json::array();
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const VariantSummary& s = summaries[k];
    Json j;
    j["name"] = s.check->name;
    j["equation"] = s.check->equation;
    j["kind"] = name_of(s.check->kind);
    j["variant"] = s.info().name;
    j["statement"] = s.info().statement;
    j["expected_to_hold"] = s.info().expected_to_hold;
    j["available"] = s.check->available;
    if (s.check->available) {
      j.update(counts_json(s));
    } else {
      j["note"] = s.check->note;
    }
    if (!searched.empty()) {
      const std::string excluded = search_exclusion(*s.check);
      if (excluded.empty())
        j["searched"] = counts_json(searched[k]);
      else
        j["search_excluded"] = excluded;
    }
    rows.push_back(j);
  }
  return rows;
}

// Writes the tightest and the first failing instance of every variant under `dir`, as
// CHECK-VARIANT<suffix>-tightest.json and -failure.json.
// With `certify`, each case stores its certificate (proofs_check/certify.hpp).
void save_cases(const std::vector<VariantSummary>& summaries, const std::string& dir,
                const std::string& suffix, bool certify) {
  for (const VariantSummary& s : summaries) {
    const std::string stem = s.check->name + "-" + s.info().name + suffix;
    if (s.tightest)
      save_case(*s.tightest, *s.check, s.variant, run_check(*s.check, *s.tightest)[s.variant], dir,
                stem + "-tightest", certify);
    if (s.first_failure)
      save_case(*s.first_failure, *s.check, s.variant,
                run_check(*s.check, *s.first_failure)[s.variant], dir, stem + "-failure", certify);
  }
}

// Certifies one saved case (proofs_check/certify.hpp). Exit 0 when the certificate decides
// and agrees with the case's recorded verdict (and with a certificate stored in it); 1 when
// it is undecided or disagrees. With --rewrite the certificate is stored in the case.
int run_certify(const ProveArgs& a, bool as_json) {
  const auto start = std::chrono::steady_clock::now();
  const Replay r = replay(a.certify);
  const Certificate c = certify(r.instance, *r.check, r.variant);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool agrees = (c.verdict == Certified::kFails && !r.recorded_holds) ||
                      (c.verdict == Certified::kHolds && r.recorded_holds) ||
                      (c.verdict == Certified::kNotApplicable && !r.outcome.applicable);
  const bool same_stored =
      r.recorded_certificate.empty() || r.recorded_certificate == name_of(c.verdict);
  // The double check's slack within its own tolerance of the enclosure.
  const double tol = std::max(r.outcome.tolerance, 1e-12);
  const bool encloses =
      !r.outcome.applicable || (r.outcome.slack >= round_down(c.recomputed.lo) - tol &&
                                r.outcome.slack <= round_up(c.recomputed.hi) + tol);
  if (a.rewrite) {
    Json j = read_json_file(a.certify);
    j["certificate"] = to_json(c);
    write_file_atomic(a.certify, j.dump(2) + "\n");
  }
  Report rep;
  rep.add("file", a.certify)
      .add("instance", r.instance.id)
      .add("check", r.check->name)
      .add("variant", r.check->variants[r.variant].name)
      .add("certified", std::string(name_of(c.verdict)));
  if (c.verdict != Certified::kNotApplicable)
    rep.add("slack_lo", round_down(c.slack.lo))
        .add("slack_hi", round_up(c.slack.hi))
        .add("slack_width", round_up(c.slack.width()));
  rep.add("note", c.note)
      .add("row_change", c.row_change)
      .add("recomputed_lo", round_down(c.recomputed.lo))
      .add("recomputed_hi", round_up(c.recomputed.hi))
      .add("double_slack", r.outcome.slack)
      .add("double_tolerance", r.outcome.tolerance)
      .add("encloses_double", encloses)
      .add("recorded_verdict", std::string(r.recorded_holds ? "holds" : "fails"))
      .add("agrees", agrees)
      .add("stored_certificate",
           r.recorded_certificate.empty() ? std::string("none") : r.recorded_certificate)
      .add("seconds", seconds);
  if (a.rewrite) rep.add("rewritten", a.certify);
  rep.print(as_json);
  return static_cast<int>(agrees && same_stored && encloses ? kExitOk : kExitCheckFailed);
}

// Re-runs one saved instance; exit 0 when it reaches the recorded verdict and slack, 1
// otherwise. With --rewrite, writes the case back in the current format.
int run_replay(const ProveArgs& a, bool as_json) {
  const Replay r = replay(a.replay);
  if (a.rewrite) rewrite_case(r, a.replay);
  Report rep;
  rep.add("file", a.replay)
      .add("instance", r.instance.id)
      .add("check", r.check->name)
      .add("variant", r.check->variants[r.variant].name)
      .add("lhs", r.outcome.lhs)
      .add("rhs", r.outcome.rhs)
      .add("slack", r.outcome.slack)
      .add("tolerance", r.outcome.tolerance)
      .add("residual", r.outcome.residual)
      .add("verdict", std::string(r.outcome.holds ? "holds" : "fails"))
      .add("recorded_verdict", std::string(r.recorded_holds ? "holds" : "fails"))
      .add("same_verdict", r.same_verdict())
      .add("recorded_slack", r.recorded_slack)
      .add("slack_difference", r.outcome.slack - r.recorded_slack)
      .add("value_tolerance", r.value_tolerance)
      .add("same_value", r.same_value());
  if (a.rewrite) rep.add("rewritten", a.replay);
  rep.print(as_json);
  return static_cast<int>(r.same_verdict() && r.same_value() ? kExitOk : kExitCheckFailed);
}

}  // namespace

void add_prove_command(CLI::App& root, Action& action) {
  auto* cmd =
      root.add_subcommand("prove", "check the paper's lemmas and theorems against exact solutions");
  auto a = std::make_shared<ProveArgs>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("--checks", a->checks, "comma-separated check names, or 'all'")
      ->capture_default_str();
  add_integer(cmd, "--instances", a->instances, Index{1}, Index{100'000'000},
              "random (Garnet-style) instances (default 200)");
  add_integer(cmd, "--builtin", a->builtin, Index{0}, Index{100'000'000},
              "instances on the teaching gridworld and chain (default 20)");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of the instance streams (default 1)");
  cmd->add_option("--search", a->search,
                  "seconds of adversarial search (NLopt SBPLX over small instances)")
      ->capture_default_str();
  add_integer(cmd, "--threads", a->threads, 0, 4096,
              "OpenMP threads (0, the default: OMP_NUM_THREADS or all cores)");
  cmd->add_option("--out", a->out,
                  "folder for the tightest and failing instances and the PNG plots");
  cmd->add_option("--json", a->json_file, "write the table as JSON to this file");
  cmd->add_option("--replay", a->replay, "re-run one saved instance file");
  cmd->add_flag("--print-json", *as_json,
                "print JSON instead of a table (with --replay or --certify FILE)");
  cmd->add_flag("--rewrite", a->rewrite,
                "with --replay: write the case back in the current format (adds problem 9's "
                "maximizer to theorem2 and cpo_bound cases); with --certify FILE: store the "
                "certificate in the case");
  auto* certify_opt =
      cmd->add_option("--certify", a->certify,
                      "decide one saved case in exact arithmetic (FILE); without FILE, with "
                      "--out: store a certificate in every case saved")
          ->expected(0, 1);
  cmd->callback([&action, a, as_json, certify_opt] {
    a->certify_saved = certify_opt->count() > 0 && a->certify.empty();
    action = [a, as_json] {
      if (!a->certify.empty()) return run_certify(*a, *as_json);
      if (a->certify_saved && a->out.empty())
        throw InputError("--certify", "needs FILE, or --out for the cases a run saves");
      if (!a->replay.empty()) return run_replay(*a, *as_json);
      if (a->builtin < 0) throw InputError("--builtin", "must not be negative");
      if (!(a->search >= 0)) throw InputError("--search", "must not be negative");
      if (a->threads < 0) throw InputError("--threads", "must not be negative");
      SuiteOptions o;
      o.checks = parse_check_list(a->checks);
      o.instances = a->instances;
      o.builtin_instances = a->builtin;
      o.seed = a->seed;
      o.threads = a->threads;
      const std::vector<VariantSummary> summaries = run_suite(o);
      std::vector<VariantSummary> searched;
      if (a->search > 0) {
        SearchOptions so;
        so.checks = o.checks;
        so.seconds = a->search;
        so.seed = a->seed;
        so.threads = a->threads;
        searched = run_search(so);
        print_table(summaries, searched, std::cout);
        for (const Check* c : o.checks)
          if (!search_exclusion(*c).empty())
            std::cout << c->name << " is not searched: " << search_exclusion(*c) << "\n";
      } else {
        print_table(summaries, std::cout);
      }
      print_problem9(summaries, std::cout);
      if (!a->json_file.empty()) {
        Json j;
        j["seed"] = a->seed;
        j["instances"] = a->instances;
        j["builtin_instances"] = a->builtin;
        j["search_seconds"] = a->search;
        j["checks"] = summaries_json(summaries, searched);
        write_file_atomic(a->json_file, j.dump(2) + "\n");
      }
      if (!a->out.empty()) {
        save_cases(summaries, a->out, "", a->certify_saved);
        save_cases(searched, a->out, "-search", a->certify_saved);
        const bool theorem3 =
            std::find(o.checks.begin(), o.checks.end(), &find_check("theorem3")) != o.checks.end();
        const PlotReport plots = write_plots(
            summaries, searched,
            theorem3 ? theorem3_curve_instances(o, 4) : std::vector<Instance>{}, a->out);
        if (!plots.note.empty()) std::cout << plots.note << "\n";
        for (const std::string& path : plots.written) std::cout << "plot: " << path << "\n";
      }
      const bool failed = expected_failure(summaries) || expected_failure(searched);
      if (failed) std::cout << "a statement expected to hold failed\n";
      return static_cast<int>(failed ? kExitCheckFailed : kExitOk);
    };
  });
}

}  // namespace mice::app
