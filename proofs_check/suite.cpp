#include "proofs_check/suite.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>

#include "lib/error.hpp"
#include "lib/table.hpp"
#include "proofs_check/certify.hpp"

namespace mice::proofs {

void record(VariantSummary& s, const Outcome& o, const Instance& x) {
  switch (o.problem9) {
    case Problem9::kNotUsed:
      break;
    case Problem9::kCertified:
    case Problem9::kUncertified:
      ++(o.problem9 == Problem9::kCertified ? s.problem9_certified : s.problem9_uncertified);
      s.problem9_max_gap = std::max(s.problem9_max_gap, o.gap);
      break;
    case Problem9::kInfeasible:
      ++s.problem9_infeasible;
      break;
    case Problem9::kSolverFailed:
      ++s.problem9_solver_failed;
      break;
  }
  s.problem9_fallbacks += o.fallback ? 1 : 0;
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
  s.slacks.push_back(o.slack);
  s.max_residual = std::max(s.max_residual, o.residual);
  if (!o.holds) {
    if (s.failures == 0) s.first_failure = x;
    ++s.failures;
  }
}

void merge(VariantSummary& into, const VariantSummary& from) {
  into.skipped += from.skipped;
  into.problem9_certified += from.problem9_certified;
  into.problem9_uncertified += from.problem9_uncertified;
  into.problem9_infeasible += from.problem9_infeasible;
  into.problem9_solver_failed += from.problem9_solver_failed;
  into.problem9_fallbacks += from.problem9_fallbacks;
  into.problem9_max_gap = std::max(into.problem9_max_gap, from.problem9_max_gap);
  if (from.instances == 0) return;
  if (into.instances == 0 || from.min_slack < into.min_slack) {
    into.min_slack = from.min_slack;
    into.min_id = from.min_id;
    into.tightest = from.tightest;
  }
  if (into.failures == 0 && from.failures > 0) into.first_failure = from.first_failure;
  into.slacks.insert(into.slacks.end(), from.slacks.begin(), from.slacks.end());
  into.instances += from.instances;
  into.failures += from.failures;
  into.max_residual = std::max(into.max_residual, from.max_residual);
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

  // Each instance is solved once and given to every available check. Blocks of instances
  // are evaluated in parallel, then recorded in index order: the result does not depend
  // on the number of threads.
  const Index total = options.instances + options.builtin_instances;
  const auto make = [&](Index i) {
    return i < options.instances
               ? random_instance(options.seed, static_cast<std::uint64_t>(i), options.random)
               : builtin_instance(options.seed, static_cast<std::uint64_t>(i - options.instances));
  };
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const Index block = 64;
  std::vector<Instance> xs(static_cast<std::size_t>(block));
  std::vector<std::vector<std::vector<Outcome>>> outcomes(static_cast<std::size_t>(block));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(block));
  for (Index begin = 0; begin < total; begin += block) {
    const Index n = std::min(block, total - begin);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (Index j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      try {
        xs[k] = make(begin + j);
        const Exact e = solve_exact(xs[k]);
        outcomes[k].assign(checks.size(), {});
        for (std::size_t c = 0; c < checks.size(); ++c)
          if (checks[c]->available) outcomes[k][c] = checks[c]->run(xs[k], e);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
    for (Index j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      if (errors[k]) std::rethrow_exception(errors[k]);
      for (std::size_t c = 0; c < checks.size(); ++c)
        for (std::size_t v = 0; v < outcomes[k][c].size(); ++v)
          record(out[first[c] + v], outcomes[k][c][v], xs[k]);
    }
  }
  return out;
}

std::string save_case(const Instance& x, const Check& check, std::size_t variant,
                      const Outcome& outcome, const std::string& dir, const std::string& name,
                      bool certify) {
  Json extra;
  extra["check"] = check.name;
  extra["variant"] = check.variants[variant].name;
  extra["verdict"] = outcome.holds ? "holds" : "fails";
  extra["lhs"] = outcome.lhs;
  extra["rhs"] = outcome.rhs;
  extra["slack"] = outcome.slack;
  extra["tolerance"] = outcome.tolerance;
  // Problem 9's maximizer goes with the case, so the replay does not depend on the build.
  Instance y = x;
  if (uses_problem9(check) && !x.problem9) y.problem9 = problem9_maximizer(x);
  if (certify && certifiable(check, variant))
    extra["certificate"] = to_json(proofs::certify(y, check, variant));
  return save_instance(y, dir, name, extra);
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
  r.recorded_slack = json_get<double>(j, "slack", path);
  if (j.contains("certificate"))
    r.recorded_certificate =
        json_get<std::string>(j.at("certificate"), "verdict", path + ".certificate");
  const double recorded_tolerance = json_get<double>(j, "tolerance", path);
  if (!(recorded_tolerance >= 0) || !std::isfinite(recorded_tolerance))
    throw InputError(path + ".tolerance", "must be a finite number >= 0");
  r.recorded_lhs = json_get<double>(j, "lhs", path);
  r.recorded_rhs = json_get<double>(j, "rhs", path);
  r.outcome = run_check(*r.check, r.instance)[r.variant];
  r.value_tolerance = std::max(
      {r.outcome.tolerance, recorded_tolerance, 1e-9 * std::max(1.0, std::abs(r.recorded_slack))});
  return r;
}

bool Replay::same_value() const {
  const auto close = [&](double now, double then) {
    return std::abs(now - then) <= value_tolerance * std::max(1.0, std::abs(then));
  };
  return std::abs(outcome.slack - recorded_slack) <= value_tolerance &&
         close(outcome.lhs, recorded_lhs) && close(outcome.rhs, recorded_rhs);
}

std::string rewrite_case(const Replay& r, const std::string& path) {
  namespace fs = std::filesystem;
  std::string stem = fs::path(path).filename().string();
  if (stem.ends_with(".json")) stem.resize(stem.size() - 5);
  const std::string dir = fs::path(path).parent_path().string();
  return save_case(r.instance, *r.check, r.variant, r.outcome, dir.empty() ? "." : dir, stem);
}

bool expected_failure(const std::vector<VariantSummary>& summaries) {
  for (const VariantSummary& s : summaries)
    if (s.info().expected_to_hold && s.failures > 0) return true;
  return false;
}

void print_table(const std::vector<VariantSummary>& summaries,
                 const std::vector<VariantSummary>& searched, std::ostream& out) {
  if (searched.size() != summaries.size())
    throw InputError("print_table", "the search covers other checks than the suite");
  TextTable t({"check", "variant", "expected", "instances", "skipped", "failures", "searched",
               "search failures", "min slack", "instance"});
  for (std::size_t k = 0; k < summaries.size(); ++k) {
    const VariantSummary &s = summaries[k], &q = searched[k];
    const bool run = s.check->available, search = q.instances + q.skipped > 0;
    const bool from_search =
        search && q.instances > 0 && (s.instances == 0 || q.min_slack < s.min_slack);
    const VariantSummary& m = from_search ? q : s;
    t.add_row({s.check->name, s.info().name, s.info().expected_to_hold ? "holds" : "may fail",
               run ? std::to_string(s.instances) : "-", run ? std::to_string(s.skipped) : "-",
               run ? std::to_string(s.failures) : "-", search ? std::to_string(q.instances) : "-",
               search ? std::to_string(q.failures) : "-",
               run ? fmt_g(m.min_slack, 4) : "not yet available", run ? m.min_id : ""});
  }
  t.print(out);
}

void print_problem9(const std::vector<VariantSummary>& summaries, std::ostream& out) {
  const Check* last = nullptr;
  for (const VariantSummary& s : summaries) {
    if (!uses_problem9(*s.check) || s.check == last) continue;
    last = s.check;  // every variant of a check shares its solves
    out << "problem 9 (" << s.check->name << "): " << s.problem9_certified
        << " certified optimal (duality gap <= " << fmt_g(kCertifiedGap, 2) << ", largest gap "
        << fmt_g(s.problem9_max_gap, 3) << "), " << s.problem9_uncertified << " not certified, "
        << s.problem9_infeasible << " infeasible (certified), " << s.problem9_solver_failed
        << " solver failures; " << s.problem9_fallbacks << " needed the multi-start fallback\n";
  }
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
