// `mice prove`: the paper's statements checked against exact finite-CMDP solutions
// (docs/theory.md, spec theory_checks.md).
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"
#include "proofs_check/suite.hpp"

namespace mice::app {

namespace {

using namespace mice::proofs;

struct ProveArgs {
  std::string checks = "all";
  Index instances = 200;
  Index builtin = 20;
  std::uint64_t seed = 1;
  std::string out, json_file, replay;
};

// The same as JSON: one object per variant.
Json summaries_json(const std::vector<VariantSummary>& summaries) {
  Json rows = Json::array();
  for (const VariantSummary& s : summaries) {
    Json j;
    j["name"] = s.check->name;
    j["equation"] = s.check->equation;
    j["kind"] = to_string(s.check->kind);
    j["variant"] = s.info().name;
    j["statement"] = s.info().statement;
    j["expected_to_hold"] = s.info().expected_to_hold;
    j["available"] = s.check->available;
    if (s.check->available) {
      j["instances"] = s.instances;
      j["skipped"] = s.skipped;
      j["failures"] = s.failures;
      j["min_slack"] = s.min_slack;
      j["min_instance"] = s.min_id;
      j["max_residual"] = s.max_residual;
    } else {
      j["note"] = s.check->note;
    }
    rows.push_back(j);
  }
  return rows;
}

// Writes the tightest and the first failing instance of every variant under `dir`.
void save_cases(const std::vector<VariantSummary>& summaries, const std::string& dir) {
  for (const VariantSummary& s : summaries) {
    const std::string stem = s.check->name + "-" + s.info().name;
    if (s.tightest)
      save_case(*s.tightest, *s.check, s.variant, run_check(*s.check, *s.tightest)[s.variant], dir,
                stem + "-tightest");
    if (s.first_failure)
      save_case(*s.first_failure, *s.check, s.variant,
                run_check(*s.check, *s.first_failure)[s.variant], dir, stem + "-failure");
  }
}

// Re-runs one saved instance; exit 0 when it reaches the recorded verdict, 1 otherwise.
int run_replay(const ProveArgs& a, bool as_json) {
  const Replay r = replay(a.replay);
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
      .add("same_verdict", r.same_verdict());
  rep.print(as_json);
  return static_cast<int>(r.same_verdict() ? kExitOk : kExitCheckFailed);
}

void add_prove_command(CLI::App& root, Action& action) {
  auto* cmd =
      root.add_subcommand("prove", "check the paper's lemmas and theorems against exact solutions");
  auto a = std::make_shared<ProveArgs>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("--checks", a->checks, "comma-separated check names, or 'all'")
      ->capture_default_str();
  cmd->add_option("--instances", a->instances, "random (Garnet-style) instances")
      ->capture_default_str();
  cmd->add_option("--builtin", a->builtin, "instances on the teaching gridworld and chain")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of the instance streams")->capture_default_str();
  cmd->add_option("--out", a->out, "folder for the tightest and failing instances");
  cmd->add_option("--json", a->json_file, "write the table as JSON to this file");
  cmd->add_option("--replay", a->replay, "re-run one saved instance file");
  cmd->add_flag("--print-json", *as_json, "print JSON instead of a table (with --replay)");
  cmd->callback([&action, a, as_json] {
    action = [a, as_json] {
      if (!a->replay.empty()) return run_replay(*a, *as_json);
      if (a->instances <= 0) throw InputError("--instances", "must be a positive number");
      if (a->builtin < 0) throw InputError("--builtin", "must not be negative");
      SuiteOptions o;
      o.checks = parse_check_list(a->checks);
      o.instances = a->instances;
      o.builtin_instances = a->builtin;
      o.seed = a->seed;
      const std::vector<VariantSummary> summaries = run_suite(o);
      print_table(summaries, std::cout);
      if (!a->json_file.empty()) {
        Json j;
        j["seed"] = a->seed;
        j["instances"] = a->instances;
        j["builtin_instances"] = a->builtin;
        j["checks"] = summaries_json(summaries);
        write_file_atomic(a->json_file, j.dump(2) + "\n");
      }
      if (!a->out.empty()) save_cases(summaries, a->out);
      const bool failed = expected_failure(summaries);
      if (failed) std::cout << "a statement expected to hold failed\n";
      return static_cast<int>(failed ? kExitCheckFailed : kExitOk);
    };
  });
}

}  // namespace

MICE_COMMAND(30, add_prove_command);

}  // namespace mice::app
