#include "proofs_check/search.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <nlopt.hpp>

#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::proofs {

namespace {

// The objective of an instance where the target variant says nothing (problem 9
// infeasible): far above any slack, so the simplex moves away from it.
constexpr double kNotApplicable = 1e6;

// Writes softmax(theta[k..k+n)) to out[0..n) and advances k.
void softmax(const std::vector<double>& theta, std::size_t& k, Index n, double* out) {
  double top = theta[k];
  for (Index i = 1; i < n; ++i) top = std::max(top, theta[k + i]);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) sum += out[i] = std::exp(theta[k + i] - top);
  for (Index i = 0; i < n; ++i) out[i] /= sum;
  k += static_cast<std::size_t>(n);
}

// An S x A table of policy rows, each a softmax of A logits.
cmdp::Policy softmax_policy(const std::vector<double>& theta, std::size_t& k, Index S, Index A) {
  cmdp::Policy pi(S, A);
  for (Index s = 0; s < S; ++s) softmax(theta, k, A, pi.row(s).data());
  return pi;
}

// An S x A table read directly from theta.
RowMat table(const std::vector<double>& theta, std::size_t& k, Index S, Index A) {
  RowMat t(S, A);
  for (Index s = 0; s < S; ++s)
    for (Index a = 0; a < A; ++a) t(s, a) = theta[k++];
  return t;
}

// One search task: the restarts minimizing the slack of one variant of one check.
struct Task {
  const Check* check = nullptr;
  std::size_t variant = 0;
  std::uint64_t stream = 0;  // seed stream of its restarts
};

// Runs one task; its summaries hold every variant of the task's check.
std::vector<VariantSummary> run_task(const Task& task, const SearchOptions& o, double seconds) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const auto remaining = [&] {
    return seconds - std::chrono::duration<double>(Clock::now() - start).count();
  };
  std::vector<VariantSummary> out(task.check->variants.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    out[v].check = task.check;
    out[v].variant = v;
  }
  Rng rng(derive_seed(o.seed, task.stream));
  const std::string stem = "search:" + std::to_string(o.seed) + ":" + task.check->name + "/" +
                           task.check->variants[task.variant].name + ":";

  // The local objective: decode, solve, record every variant, return the target's slack
  // (relative to the tolerance for identities).
  struct Objective {
    const Task* task;
    SearchShape shape;
    std::string id;
    std::vector<VariantSummary>* out;
    Index evaluations = 0;
  } f{&task, {}, "", &out};
  const auto eval = [](const std::vector<double>& theta, std::vector<double>&, void* data) {
    auto* f = static_cast<Objective*>(data);
    const Instance x = decode_instance(f->shape, theta, f->id);
    const std::vector<Outcome> outcomes = f->task->check->run(x, solve_exact(x));
    for (std::size_t v = 0; v < outcomes.size(); ++v) record((*f->out)[v], outcomes[v], x);
    ++f->evaluations;
    const Outcome& target = outcomes[f->task->variant];
    if (!target.applicable) return kNotApplicable;
    // An identity's slack is smallest where its tolerance is: search the share of the
    // tolerance used instead, 1 - |lhs - rhs| / tolerance.
    const bool identity = f->task->check->kind == Kind::Identity && target.tolerance > 0;
    return identity ? target.slack / target.tolerance : target.slack;
  };

  for (Index restart = 0;; ++restart) {
    const Index left =
        o.max_evaluations > 0 ? o.max_evaluations - f.evaluations : o.restart_evaluations;
    if (left <= 0 || (o.seconds > 0 && remaining() <= 0)) break;
    // A random shape, t and starting point in the box.
    f.shape.states = uniform_int(rng, o.min_states, o.max_states);
    f.shape.actions = uniform_int(rng, o.min_actions, o.max_actions);
    f.shape.horizon = uniform_int(rng, 1, 50);
    f.id = stem + std::to_string(restart);
    std::vector<double> lower, upper;
    search_bounds(f.shape, o.box, lower, upper);
    const std::size_t n = lower.size();
    std::vector<double> theta(n), step(n);
    for (std::size_t i = 0; i < n; ++i) {
      theta[i] = uniform(rng, lower[i], upper[i]);
      step[i] = 0.25 * (upper[i] - lower[i]);
    }
    nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(n));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_initial_step(step);
    opt.set_min_objective(eval, &f);
    opt.set_maxeval(static_cast<int>(std::min(left, o.restart_evaluations)));
    if (o.seconds > 0) opt.set_maxtime(remaining());
    opt.set_xtol_rel(1e-12);
    double best = 0.0;
    try {
      opt.optimize(theta, best);
    } catch (const nlopt::roundoff_limited&) {
      // The simplex stopped on rounding: the restart is over, its evaluations are recorded.
    }
  }
  return out;
}

}  // namespace

std::string search_exclusion(const Check& check) {
  if (check.kind == Kind::Convergence)
    return "a learning run of 1.5e5 updates per pair per evaluation, and its verdict "
           "depends on the run's noise: searched by the random suite only";
  return "";
}

Index search_dimension(const SearchShape& s) {
  const Index SA = s.states * s.actions;
  return SA * s.states + s.states + 5 * SA + 4;
}

void search_bounds(const SearchShape& shape, const SearchBox& box, std::vector<double>& lower,
                   std::vector<double>& upper) {
  const Index S = shape.states, SA = shape.states * shape.actions;
  lower.clear();
  upper.clear();
  const auto add = [&](Index count, double lo, double hi) {
    lower.insert(lower.end(), static_cast<std::size_t>(count), lo);
    upper.insert(upper.end(), static_cast<std::size_t>(count), hi);
  };
  add(SA * S + S, -box.logit, box.logit);  // P and rho
  add(SA, box.min_reward, 1.0);            // R
  add(SA, 0.0, 1.0);                       // c^E
  add(2 * SA, -box.logit, box.logit);      // pi and pi'
  add(SA, 0.0, 1.0);                       // c^I / (h/2)
  add(1, box.min_gamma, box.max_gamma);
  add(1, box.min_h, box.max_h);
  add(1, box.min_delta, box.max_delta);
  add(1, -0.5, 1.0);  // xi of the threshold
}

Instance decode_instance(const SearchShape& shape, const std::vector<double>& theta,
                         const std::string& id) {
  const Index S = shape.states, A = shape.actions;
  std::size_t k = 0;
  Instance x;
  x.id = id;
  x.horizon = shape.horizon;
  cmdp::Cmdp& m = x.model;
  m.num_states = S;
  m.num_actions = A;

  // Transitions and the initial distribution: softmax rows (every entry positive).
  std::vector<Triplet> t;
  std::vector<double> row(static_cast<std::size_t>(S));
  for (Index sa = 0; sa < S * A; ++sa) {
    softmax(theta, k, S, row.data());
    for (Index s = 0; s < S; ++s)
      t.emplace_back(static_cast<int>(sa), static_cast<int>(s), row[static_cast<std::size_t>(s)]);
  }
  m.P.resize(S * A, S);
  m.P.setFromTriplets(t.begin(), t.end());
  m.P.makeCompressed();
  m.rho.resize(S);
  softmax(theta, k, S, m.rho.data());

  m.R = table(theta, k, S, A);
  m.C = table(theta, k, S, A);
  x.pi = softmax_policy(theta, k, S, A);
  x.pi_next = softmax_policy(theta, k, S, A);
  const RowMat fraction = table(theta, k, S, A).cwiseMax(0.0).cwiseMin(1.0);
  m.gamma = theta[k++];
  x.h = theta[k++];
  x.delta = theta[k++];
  const double xi = theta[k++];
  x.intrinsic = fraction * (x.h / 2);
  set_threshold(x, xi);
  return x;
}

std::vector<VariantSummary> run_search(const SearchOptions& o) {
  if (!(o.seconds > 0) && o.max_evaluations <= 0)
    throw InputError("--search", "needs a time or an evaluation budget");
  if (o.min_states < 1 || o.max_states < o.min_states || o.min_actions < 1 ||
      o.max_actions < o.min_actions)
    throw InputError("search", "bad ranges of states or actions");
  std::vector<const Check*> checks = o.checks;
  if (checks.empty())
    for (const Check& c : registry()) checks.push_back(&c);

  // One task per variant of every searched check, its seed stream from the registry position.
  std::vector<Task> tasks;
  for (const Check* c : checks) {
    if (!c->available || !search_exclusion(*c).empty()) continue;
    const auto position = static_cast<std::uint64_t>(c - registry().data());
    for (std::size_t v = 0; v < c->variants.size(); ++v) tasks.push_back({c, v, 64 * position + v});
  }

  // The variants run in parallel; each gets an equal share of the threads' total time.
  const int wanted = o.threads > 0 ? o.threads : omp_get_max_threads();
  const int threads = std::max(1, std::min(wanted, static_cast<int>(tasks.size())));
  const double seconds =
      tasks.empty() ? 0.0 : o.seconds * threads / static_cast<double>(tasks.size());
  std::vector<std::vector<VariantSummary>> results(tasks.size());
  std::vector<std::exception_ptr> errors(tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    try {
      results[k] = run_task(tasks[k], o, seconds);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  // Merge in task order: one summary per variant of every selected check.
  std::vector<VariantSummary> out;
  for (const Check* c : checks)
    for (std::size_t v = 0; v < c->variants.size(); ++v) {
      VariantSummary s;
      s.check = c;
      s.variant = v;
      for (std::size_t k = 0; k < tasks.size(); ++k)
        if (tasks[k].check == c) merge(s, results[k][v]);
      out.push_back(std::move(s));
    }
  return out;
}

}  // namespace mice::proofs
