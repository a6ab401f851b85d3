#include "finite_cmdp/learning/experiments.hpp"

#include <algorithm>
#include <cmath>

#include "finite_cmdp/optimal.hpp"
#include "lib/error.hpp"
#include "lib/rng.hpp"
#include "lib/stats/stats.hpp"

namespace mice::cmdp {

RowMat random_intrinsic_table(const Cmdp& m, std::uint64_t seed) {
  Rng rng(seed);
  RowMat g(m.num_states, m.num_actions);
  for (Index s = 0; s < m.num_states; ++s)
    for (Index a = 0; a < m.num_actions; ++a) g(s, a) = uniform(rng, 0.0, 0.5);
  return g;
}

// ---------------------------------------------------------------------------------------
// Lemma 2

double lemma2_max_error(const std::vector<double>& q, const std::vector<double>& t, double q_star,
                        double alpha, const std::vector<Index>& starts, Index* count) {
  const Index M = static_cast<Index>(t.size());
  double worst = 0.0;
  for (const Index n : starts) {
    for (Index m = 1; n + m <= M; ++m) {
      // Right side of eq. 30, summed term by term.
      double sum = 0.0, w = 1.0;
      for (Index i = 1; i <= m; ++i) {
        sum += w * t[n + m - i];
        w *= 1.0 - alpha;
      }
      const double rhs = std::pow(1.0 - alpha, double(m)) * (q_star - q[n]) - alpha * sum;
      const double lhs = q_star - q[n + m];
      worst = std::max(worst, std::abs(lhs - rhs));
      if (count) ++*count;
    }
  }
  return worst;
}

namespace {

// Per-pair records of one learner: values before each update and two target differences.
struct Lemma2Recorder {
  const RowMat* q_star;
  Index max_records;
  std::vector<std::vector<double>> q, t_actual, t_printed;

  void operator()(const UpdateInfo& u, const QLearner& learner) {
    auto& qs = q[u.sa];
    if (static_cast<Index>(qs.size()) > max_records) return;
    qs.push_back(learner.Q().data()[u.sa]);
    if (static_cast<Index>(t_actual[u.sa].size()) >= max_records) return;
    const double star = q_star->data()[u.sa];
    t_actual[u.sa].push_back(u.target - star);
    t_printed[u.sa].push_back(u.extrinsic + u.intrinsic + learner.expected_bootstrap(u.sa) - star);
  }
};

// Runs one learner with the recorder; closes each pair's value list with its final value.
Lemma2Recorder record(const Cmdp& m, const QLearningParams& qp, const RowMat& g,
                      const RowMat& q_star, Index updates, Index max_records) {
  const Index pairs = m.num_states * m.num_actions;
  Lemma2Recorder rec{&q_star, max_records, std::vector<std::vector<double>>(pairs),
                     std::vector<std::vector<double>>(pairs),
                     std::vector<std::vector<double>>(pairs)};
  QLearner learner(m, qp, &g);
  learner.run(updates, rec);
  for (Index sa = 0; sa < pairs; ++sa)
    if (rec.q[sa].size() == rec.t_actual[sa].size()) rec.q[sa].push_back(learner.Q().data()[sa]);
  return rec;
}

}  // namespace

const params::Table<Lemma2Params>& lemma2_table() {
  using P = Lemma2Params;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("updates", &P::updates, "updates of the whole table")
        .in(Range::closed(1, 1e12))
        .add("alpha", &P::alpha, "constant step size")
        .in(Range::open_closed(0, 1))
        .add("records", &P::max_records, "recorded updates per pair")
        .in(Range::closed(2, 1e9))
        .embed("", cost::decay_table(), [](P& p) -> cost::IntrinsicDecay& { return p; })
        .add("seed", &P::seed, "seed of the learner and of g");
    return t;
  }();
  return table;
}

void validate(const Lemma2Params& p) { lemma2_table().check(p, params::flag_name); }

Lemma2Result check_lemma2(const Cmdp& m, const Lemma2Params& p) {
  validate(p);
  const OptimalSolution star = min_cost(m);
  const RowMat g = random_intrinsic_table(m, derive_seed(p.seed, 1));

  // Constant step size, table c^I, uniform pairs; sampled and printed bootstraps.
  QLearningParams qp;
  qp.schedule = StepSchedule::Constant;
  qp.alpha = p.alpha;
  qp.intrinsic = IntrinsicSource::Table;
  static_cast<cost::IntrinsicDecay&>(qp) = p;  // h and gamma_I
  qp.seed = p.seed;
  const Lemma2Recorder sampled = record(m, qp, g, star.Q, p.updates, p.max_records);
  qp.target = TargetKind::Expected;
  const Lemma2Recorder expected = record(m, qp, g, star.Q, p.updates, p.max_records);

  // Check eq. 30 for every pair from three start points.
  Lemma2Result r;
  r.scale = std::max(1.0, star.Q.cwiseAbs().maxCoeff());
  r.residual = star.residual;
  for (Index sa = 0; sa < m.num_states * m.num_actions; ++sa) {
    const double q_star = star.Q.data()[sa];
    for (const Lemma2Recorder* rec : {&sampled, &expected}) {
      const Index M = static_cast<Index>(rec->t_actual[sa].size());
      if (M < 2) continue;
      const std::vector<Index> starts = {0, M / 3, (2 * M) / 3};
      if (rec == &sampled) {
        ++r.pairs;
        r.error_proof_form =
            std::max(r.error_proof_form, lemma2_max_error(rec->q[sa], rec->t_actual[sa], q_star,
                                                          p.alpha, starts, &r.identities));
        r.error_printed_sampled =
            std::max(r.error_printed_sampled,
                     lemma2_max_error(rec->q[sa], rec->t_printed[sa], q_star, p.alpha, starts));
      } else {
        r.error_printed_expected =
            std::max(r.error_printed_expected,
                     lemma2_max_error(rec->q[sa], rec->t_printed[sa], q_star, p.alpha, starts));
      }
    }
  }
  r.rel_proof_form = r.error_proof_form / r.scale;
  r.rel_printed_sampled = r.error_printed_sampled / r.scale;
  r.rel_printed_expected = r.error_printed_expected / r.scale;
  r.proof_form_holds = r.rel_proof_form <= kLemma2Tolerance;
  r.printed_sampled_holds = r.rel_printed_sampled <= kLemma2Tolerance;
  r.printed_expected_holds = r.rel_printed_expected <= kLemma2Tolerance;
  return r;
}

// ---------------------------------------------------------------------------------------
// Theorem 3

double fit_log_slope(const std::vector<Index>& x, const std::vector<double>& y, double fraction) {
  // Points with t > 0 and error > 0 in the tail.
  const std::size_t n = x.size();
  const std::size_t first =
      n - std::max<std::size_t>(2, std::size_t(std::ceil(fraction * double(n))));
  double sx = 0, sy = 0, sxx = 0, sxy = 0, k = 0;
  for (std::size_t i = std::min(first, n); i < n; ++i) {
    if (x[i] <= 0 || !(y[i] > 0.0)) continue;
    const double lx = std::log(double(x[i])), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    k += 1;
  }
  const double den = k * sxx - sx * sx;
  return k >= 2 && den > 0.0 ? (k * sxy - sx * sy) / den : 0.0;
}

const params::Table<ConvergeParams>& converge_table() {
  using P = ConvergeParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("updates", &P::updates, "total updates per run")
        .in(Range::closed(10, 1e12))
        .add("power", &P::power, "step size 1/(1+n(s,a))^p")
        .in(Range::open_closed(0.5, 1))
        .embed("", schedule_table(), [](P& p) -> IntrinsicSchedule& { return p; })
        .in("gamma_I", Range::open(0, 1))  // 1 is the control run
        .add("samples", &P::samples, "log-spaced error samples")
        .in(Range::closed(3, 1e6))
        .add("tail", &P::tail_fraction, "fraction of samples used for the rate fit")
        .in(Range::open_closed(0, 1))
        .add("required_drop", &P::required_drop,
             "initial / final error the decaying run must reach")
        .in(Range::above(1))
        .add("seed", &P::seed, "seed of the learners and of g");
    return t;
  }();
  return table;
}

void validate(const ConvergeParams& p) { converge_table().check(p, params::flag_name); }

ConvergeResult run_converge(const Cmdp& m, const ConvergeParams& p) {
  validate(p);

  // Exact optima of c^E and of c^E + h g.
  const RowMat g = random_intrinsic_table(m, derive_seed(p.seed, 1));
  const OptimalSolution qc = min_cost(m);
  const OptimalSolution qei = policy_iteration(m, m.C + p.h * g, Sense::Minimize);

  // Log-spaced sample times, t = 0 first.
  std::vector<Index> times = {0};
  for (Index k = 0; k < p.samples - 1; ++k) {
    const double e = double(k) / double(p.samples - 2);
    const Index t = static_cast<Index>(std::llround(std::pow(double(p.updates), e)));
    if (t > times.back()) times.push_back(t);
  }
  times.back() = p.updates;

  // One learner per run, errors measured at the sample times.
  QLearningParams qp;
  qp.schedule = StepSchedule::Polynomial;
  qp.power = p.power;
  qp.intrinsic = IntrinsicSource::Table;
  static_cast<IntrinsicSchedule&>(qp) = p;  // h, gamma_I (set per run below) and the clock
  qp.seed = p.seed;
  auto trace = [&](double gamma_I, std::vector<std::pair<const RowMat*, ErrorCurve*>> targets) {
    qp.gamma_I = gamma_I;
    QLearner learner(m, qp, &g);
    for (const Index t : times) {
      learner.run(t - learner.updates());
      for (auto& [star, curve] : targets) {
        curve->t.push_back(t);
        curve->error.push_back((learner.Q() - *star).cwiseAbs().maxCoeff());
      }
    }
    for (auto& [star, curve] : targets)
      curve->rate = fit_log_slope(curve->t, curve->error, p.tail_fraction);
  };
  ConvergeResult r;
  trace(p.gamma_I, {{&qc.Q, &r.decaying}});
  trace(1.0, {{&qc.Q, &r.control_to_qc}, {&qei.Q, &r.control_to_qei}});

  // Verdicts.
  r.optima_gap = (qei.Q - qc.Q).cwiseAbs().maxCoeff();
  r.drop = r.decaying.initial() / std::max(1e-300, r.decaying.final_error());
  r.decaying_converged = r.drop >= p.required_drop;
  r.control_converged_to_ei = r.control_to_qei.final_error() < r.control_to_qc.final_error() &&
                              r.control_to_qei.final_error() <= 0.1 * r.optima_gap;
  r.residual = std::max(qc.residual, qei.residual);
  return r;
}

// ---------------------------------------------------------------------------------------
// Section 4.1

SeedStatistic seed_statistic(std::vector<double> values, double confidence) {
  if (values.size() < 2) throw InputError("--seeds", "needs at least 2 seeds for an interval");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError("--confidence", "must be in (0, 1)");
  const stats::Interval i = stats::t_interval(values, confidence);
  SeedStatistic s;
  s.mean = i.estimate;
  s.low = i.low;
  s.high = i.high;
  s.values = std::move(values);
  return s;
}

const params::Table<UnderestimationParams>& underestimation_table() {
  using P = UnderestimationParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("seeds", &P::seeds, "independent seeds")
        .in(Range::closed(2, 1e6))
        .add("updates", &P::updates, "updates per seed and learner")
        .in(Range::closed(1, 1e12))
        .add("alpha", &P::alpha, "constant step size")
        .in(Range::open_closed(0, 1))
        .add("noise", &P::noise_std, "std of the zero-mean noise on each Q(s',a')")
        .in(Range::at_least(0))
        .embed("", schedule_table(), [](P& p) -> IntrinsicSchedule& { return p; })
        .add("snapshots", &P::snapshots, "error snapshots during a run (at most updates)")
        .in(Range::closed(1, 1e6))
        .add("confidence", &P::confidence, "level of the Student-t intervals")
        .in(Range::open(0, 1))
        .add("seed", &P::seed, "base seed");
    return t;
  }();
  return table;
}

void validate(const UnderestimationParams& p) {
  underestimation_table().check(p, params::flag_name);
  if (p.snapshots > p.updates) throw InputError("--snapshots", "must be at most --updates");
}

UnderestimationResult run_underestimation(const Cmdp& m, const UnderestimationParams& p) {
  validate(p);
  const OptimalSolution star = min_cost(m);
  const RowMat g = random_intrinsic_table(m, derive_seed(p.seed, 1));

  // The two learners share everything but the intrinsic cost.
  QLearningParams qp;
  qp.schedule = StepSchedule::Constant;
  qp.alpha = p.alpha;
  qp.noise_std = p.noise_std;
  static_cast<IntrinsicSchedule&>(qp) = p;  // h, gamma_I and the clock
  auto run_one = [&](IntrinsicSource source, std::uint64_t seed, double& final_error) {
    qp.intrinsic = source;
    qp.seed = seed;
    QLearner learner(m, qp, &g);
    double during = 0.0, error = 0.0;
    for (Index k = 1; k <= p.snapshots; ++k) {
      learner.run((p.updates * k) / p.snapshots - learner.updates());
      error = (learner.Q() - star.Q).mean();
      during += error;
    }
    final_error = error;
    return during / double(p.snapshots);
  };

  // Independent seeds; the same seed drives both learners.
  std::vector<double> pf, ef, pd, ed;
  for (Index i = 0; i < p.seeds; ++i) {
    const std::uint64_t seed = derive_seed(p.seed, 100 + static_cast<std::uint64_t>(i));
    double f = 0.0;
    pd.push_back(run_one(IntrinsicSource::None, seed, f));
    pf.push_back(f);
    ed.push_back(run_one(IntrinsicSource::Table, seed, f));
    ef.push_back(f);
  }
  UnderestimationResult r;
  r.plain_final = seed_statistic(pf, p.confidence);
  r.ei_final = seed_statistic(ef, p.confidence);
  r.plain_during = seed_statistic(pd, p.confidence);
  r.ei_during = seed_statistic(ed, p.confidence);
  r.residual = star.residual;
  return r;
}

}  // namespace mice::cmdp
