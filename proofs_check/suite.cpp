#include "proofs_check/suite.hpp"

#include <algorithm>

#include "lib/error.hpp"
#include "lib/table.hpp"

namespace mice::proofs {

void record(VariantSummary& s, const Outcome& o, const Instance& x) {
  if (!o.applicable) {
    ++s.skipped;
    return;
  }
  if (s.instances == 0 || o.slack < s.min_slack) {
    s.min_slack = o.slack;
    s.min_id = x.id;
    s.tightest = x;
  }
  ++s.instances;
  s.max_residual = std::max(s.max_residual, o.residual);
  if (!o.holds) {
    if (s.failures == 0) s.first_failure = x;
    ++s.failures;
  }
}

std::vector<Outcome> run_check(const Check& check, const Instance& x) {
  if (!check.available || !check.run) throw InputError(check.name, check.note);
  return check.run(x, solve_exact(x));
}

std::vector<VariantSummary> run_suite(const SuiteOptions& options) {
  std::vector<const Check*> checks = options.checks;
  if (checks.empty())
    for (const Check& c : registry()) checks.push_back(&c);

  // One summary per variant, in registry order.
  std::vector<VariantSummary> out;
  std::vector<std::size_t> first;  // index of each check's first summary
  for (const Check* c : checks) {
    first.push_back(out.size());
    for (std::size_t v = 0; v < c->variants.size(); ++v) {
      VariantSummary s;
      s.check = c;
      s.variant = v;
      out.push_back(std::move(s));
    }
  }

  // Each instance is solved once and given to every available check.
  const Index total = options.instances + options.builtin_instances;
  for (Index i = 0; i < total; ++i) {
    const Instance x =
        i < options.instances
            ? random_instance(options.seed, static_cast<std::uint64_t>(i), options.random)
            : builtin_instance(options.seed, static_cast<std::uint64_t>(i - options.instances));
    const Exact e = solve_exact(x);
    for (std::size_t k = 0; k < checks.size(); ++k) {
      if (!checks[k]->available) continue;
      const std::vector<Outcome> outcomes = checks[k]->run(x, e);
      for (std::size_t v = 0; v < outcomes.size(); ++v) record(out[first[k] + v], outcomes[v], x);
    }
  }
  return out;
}

std::string save_case(const Instance& x, const Check& check, std::size_t variant,
                      const Outcome& outcome, const std::string& dir, const std::string& name) {
  Json extra;
  extra["check"] = check.name;
  extra["variant"] = check.variants[variant].name;
  extra["verdict"] = outcome.holds ? "holds" : "fails";
  extra["lhs"] = outcome.lhs;
  extra["rhs"] = outcome.rhs;
  extra["slack"] = outcome.slack;
  extra["tolerance"] = outcome.tolerance;
  return save_instance(x, dir, name, extra);
}

Replay replay(const std::string& path) {
  Json j;
  Replay r;
  r.instance = load_instance(path, &j);
  r.check = &find_check(json_get<std::string>(j, "check", path));
  const std::string variant = json_get<std::string>(j, "variant", path);
  const auto& vs = r.check->variants;
  const auto it =
      std::find_if(vs.begin(), vs.end(), [&](const Variant& v) { return v.name == variant; });
  if (it == vs.end())
    throw InputError(path + ".variant", "unknown variant '" + variant + "' of " + r.check->name);
  r.variant = static_cast<std::size_t>(it - vs.begin());
  const std::string verdict = json_get<std::string>(j, "verdict", path);
  if (verdict != "holds" && verdict != "fails")
    throw InputError(path + ".verdict", "must be 'holds' or 'fails'");
  r.recorded_holds = verdict == "holds";
  r.outcome = run_check(*r.check, r.instance)[r.variant];
  return r;
}

bool expected_failure(const std::vector<VariantSummary>& summaries) {
  for (const VariantSummary& s : summaries)
    if (s.info().expected_to_hold && s.failures > 0) return true;
  return false;
}

void print_table(const std::vector<VariantSummary>& summaries, std::ostream& out) {
  TextTable t({"check", "variant", "expected", "instances", "skipped", "failures", "min slack",
               "instance"});
  for (const VariantSummary& s : summaries) {
    const bool run = s.check->available;
    t.add_row({s.check->name, s.info().name, s.info().expected_to_hold ? "holds" : "may fail",
               run ? std::to_string(s.instances) : "-", run ? std::to_string(s.skipped) : "-",
               run ? std::to_string(s.failures) : "-",
               run ? fmt_g(s.min_slack, 4) : "not yet available", run ? s.min_id : ""});
  }
  t.print(out);
}

}  // namespace mice::proofs
