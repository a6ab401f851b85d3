// Tests of the tabular safe policy optimizers: the episode estimator against exact
// values, the PID multiplier against hand-worked steps, the CPO step's constraints, the
// dual trust-region solver against SLSQP, and whole runs on the teaching gridworld.
// Source: finite_cmdp/evaluate.cpp, finite_cmdp/generators.cpp,
//   finite_cmdp/learning/safe_training.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/safe_training.hpp"
#include "lib/error.hpp"

using namespace mice;
using namespace mice::cmdp;

namespace {

// A 3-state chain with short episodes (gamma 0.6) and a non-uniform policy.
Cmdp tiny_chain() {
  ChainParams c;
  c.n = 3;
  c.gamma = 0.6;
  c.threshold = 0.5;
  return chain(c);
}

Policy tilted_policy(const Cmdp& m) {
  Policy pi(m.num_states, m.num_actions);
  for (Index s = 0; s < m.num_states; ++s)
    pi.row(s) << 0.3 + 0.1 * double(s), 0.7 - 0.1 * double(s);
  return pi;
}

// Per-episode sums of the returns-to-go and visit counts of every pair (computed here,
// independently of estimate()), and the cluster standard error of the ratio estimate
// sum Y / sum N: sqrt(sum_e (Y_e - q N_e)^2) / sum_e N_e (episodes are i.i.d.).
struct ClusterStats {
  RowMat mean, se;
};
ClusterStats cluster_stats(const Cmdp& m, const EpisodeBatch& b, bool cost) {
  const Index S = m.num_states, A = m.num_actions, E = b.episodes();
  std::vector<RowMat> Y(E, RowMat::Zero(S, A)), N(E, RowMat::Zero(S, A));
  RowMat sum_y = RowMat::Zero(S, A), sum_n = RowMat::Zero(S, A);
  for (Index e = 0; e < E; ++e) {
    for (Index t = b.begin[e]; t < b.begin[e + 1]; ++t) {
      double go = 0.0;
      for (Index u = t; u < b.begin[e + 1]; ++u) go += cost ? b.cost[u] : b.reward[u];
      Y[e](b.state[t], b.action[t]) += go;
      N[e](b.state[t], b.action[t]) += 1.0;
    }
    sum_y += Y[e];
    sum_n += N[e];
  }
  ClusterStats c{sum_y.cwiseQuotient(sum_n), RowMat::Zero(S, A)};
  for (Index e = 0; e < E; ++e) c.se += (Y[e] - c.mean.cwiseProduct(N[e])).cwiseAbs2();
  c.se = c.se.cwiseSqrt().cwiseQuotient(sum_n);
  return c;
}

// z of a two-sided test at about 1e-5 per comparison (normal quantile 4.42): with a
// dozen comparisons the test fails by chance with probability about 1e-4.
constexpr double kZ = 4.5;

}  // namespace

TEST_CASE("episode estimates converge to the exact Q, A, J_C and d (CLT bound)", "[safe]") {
  const Cmdp m = tiny_chain();
  const Policy pi = tilted_policy(m);
  const Evaluation exact = evaluate(m, pi);
  EpisodeSampler sampler(m, 7);
  SamplingParams sp;
  sp.episodes = 20000;
  EpisodeBatch batch;
  sampler.sample(pi, sp, batch);
  Estimate est;
  estimate(m, pi, batch, nullptr, est);

  // Episode lengths are geometric with mean 1 / (1 - gamma) = 2.5 (sd sqrt(gamma)/(1-gamma)).
  const double mean_length = double(batch.steps()) / double(batch.episodes());
  CHECK(std::abs(mean_length - 2.5) <= kZ * std::sqrt(0.6) / 0.4 / std::sqrt(20000.0));

  // Q within kZ cluster standard errors; A within the errors of Q(s, a) and of V(s).
  for (bool cost : {false, true}) {
    const ClusterStats c = cluster_stats(m, batch, cost);
    const RowMat& Q = cost ? est.Q_C : est.Q_R;
    const RowMat& Qx = cost ? exact.Q_C : exact.Q_R;
    const RowMat& Ah = cost ? est.A_C : est.A_R;
    const RowMat& Ax = cost ? exact.A_C : exact.A_R;
    for (Index s = 0; s < m.num_states; ++s)
      for (Index a = 0; a < m.num_actions; ++a) {
        INFO("cost " << cost << " s " << s << " a " << a);
        REQUIRE(est.visits(s, a) > 100);
        CHECK(Q(s, a) == Approx(c.mean(s, a)).epsilon(1e-12));
        CHECK(std::abs(Q(s, a) - Qx(s, a)) <= kZ * c.se(s, a));
        CHECK(std::abs(Ah(s, a) - Ax(s, a)) <= kZ * (c.se(s, a) + c.se.row(s).maxCoeff()));
      }
  }

  // J_C: the mean of i.i.d. episode costs; d(s): the visit frequencies.
  std::vector<double> totals;
  for (Index e = 0; e < batch.episodes(); ++e) {
    double c = 0.0;
    for (Index t = batch.begin[e]; t < batch.begin[e + 1]; ++t) c += batch.cost[t];
    totals.push_back(c);
  }
  double ss = 0.0;
  for (double c : totals) ss += (c - est.J_C) * (c - est.J_C);
  const double sd = std::sqrt(ss / double(totals.size() - 1));
  CHECK(std::abs(est.J_C - exact.J_C) <= kZ * sd / std::sqrt(double(totals.size())));
  CHECK(est.occupancy.sum() == Approx(1.0).epsilon(1e-12));
  CHECK((est.occupancy - exact.occupancy).cwiseAbs().maxCoeff() < 0.02);
  // sum_a pi(a|s) A(s, a) = 0 by construction.
  CHECK(pi.cwiseProduct(est.A_R).rowwise().sum().cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("unvisited actions get zero advantage and intrinsic costs are averaged", "[safe]") {
  const Cmdp m = tiny_chain();
  Policy pi = Policy::Zero(3, 2);
  pi.col(1).setOnes();  // always forward: action 0 is never taken
  EpisodeSampler sampler(m, 1);
  SamplingParams sp;
  sp.episodes = 50;
  EpisodeBatch batch;
  sampler.sample(pi, sp, batch);
  std::vector<double> ci(batch.steps());
  for (Index t = 0; t < batch.steps(); ++t) ci[t] = double(batch.state[t]);  // c^I = s
  Estimate est;
  estimate(m, pi, batch, &ci, est);
  for (Index s = 0; s < 3; ++s) {
    if (est.visits.row(s).sum() == 0) continue;
    CHECK(est.visits(s, 0) == 0.0);
    CHECK(est.A_R(s, 0) == Approx(0.0).margin(1e-12));
    CHECK(est.A_R(s, 1) == Approx(0.0).margin(1e-12));
    CHECK(est.intrinsic(s, 1) == Approx(double(s)));
  }
  double total = 0.0;
  for (double c : ci) total += c;
  CHECK(est.J_I == Approx(total / 50.0));
}

TEST_CASE("the softmax NPG step stays within its KL target and follows the advantage", "[safe]") {
  const Cmdp m = gridworld({});
  const Policy pi = uniform_policy(m);
  const Evaluation e = evaluate(m, pi);
  TabularPidLagParams p;
  double kl = 0.0;
  const Policy next = softmax_npg_step(pi, e.occupancy, e.A_R, p, &kl);
  CHECK(kl <= p.target_kl * (1 + 1e-9));
  CHECK(kl >= p.target_kl * 0.999);  // the bisection reaches the target
  CHECK(evaluate(m, next).J_R > e.J_R);
  for (Index s = 0; s < m.num_states; ++s) CHECK(next.row(s).sum() == Approx(1.0));
}

TEST_CASE("the CPO step meets the trust region and the linearized constraint", "[safe]") {
  const Cmdp m = gridworld({});
  const Policy pi = uniform_policy(m);
  const Evaluation e = evaluate(m, pi);
  TabularCpoParams p;
  p.exploration_floor = 0.0;
  for (TrustRegionMethod method : {TrustRegionMethod::Dual, TrustRegionMethod::Slsqp}) {
    p.method = method;
    // Feasible: pi_k meets the linearized constraint (threshold above J_C).
    const CpoInputs in{e.occupancy, e.A_R, e.A_C, e.J_C, m.gamma, e.J_C + 0.05};
    const CpoStep step = cpo_step(pi, in, p);
    CHECK(step.kind == CpoCase::Feasible);
    CHECK(step.feasible);
    CHECK(step.kl <= p.target_kl + 1e-10);
    CHECK(step.linearized_cost <= in.threshold + 1e-10);
    CHECK(step.linearized_cost ==
          Approx(e.J_C +
                 e.occupancy.dot(step.pi.cwiseProduct(e.A_C).rowwise().sum()) / (1 - m.gamma)));
    // The objective moved up from 0 (its value at pi_k).
    CHECK(e.occupancy.dot(step.pi.cwiseProduct(e.A_R).rowwise().sum()) > 1e-4);

    // Infeasible: threshold 0 is out of reach in one step; the step lowers the cost.
    const CpoInputs hard{e.occupancy, e.A_R, e.A_C, e.J_C, m.gamma, 0.0};
    const CpoStep rec = cpo_step(pi, hard, p);
    CHECK(rec.kind == CpoCase::Infeasible);
    CHECK_FALSE(rec.feasible);
    CHECK(rec.kl <= p.target_kl + 1e-10);
    CHECK(rec.linearized_cost < e.J_C - 0.1);
  }
}

TEST_CASE("the dual trust-region solver matches SLSQP", "[safe]") {
  // Random garnet problems: same objective value, both feasible.
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    GarnetParams g;
    g.states = 8;
    g.actions = 3;
    g.seed = seed;
    g.threshold = 1.0;
    const Cmdp m = garnet(g);
    const Policy pi = uniform_policy(m);
    const Evaluation e = evaluate(m, pi);
    TrustRegionProblem p;
    p.pi_k = pi;
    p.occupancy = e.occupancy;
    p.objective = e.A_R;
    p.constraint = e.A_C;
    p.offset = e.J_C;
    p.gamma = m.gamma;
    p.threshold = e.J_C - 0.02 * double(seed);  // seed 0: pi_k on the boundary
    p.delta = 0.02;
    const TrustRegionResult a = solve_trust_region(p), b = solve_trust_region_dual(p);
    INFO("seed " << seed << ": " << a.status << " / " << b.status);
    REQUIRE(a.feasible);
    REQUIRE(b.feasible);
    CHECK(b.objective == Approx(a.objective).epsilon(1e-5).margin(1e-9));
  }
}

TEST_CASE("the four algorithms on the teaching gridworld (defaults, seed 0)", "[safe]") {
  // Measured (docs/tabular.md): from the uniform policy (J_R 0.054, J_C 2.57, d = 0.1)
  // every run ends with J_C <= d + 0.15 (a 10x drop at least); all but MICE-CPO improve
  // J_R; MICE-CPO with the paper's h = 0.6 ends safe but with J_R near 0.
  const Cmdp m = gridworld({});
  SafeTrainingParams p;
  for (SafeAlgorithm algo : all_safe_algorithms()) {
    p.algorithm = algo;
    const SafeTrainingTrace t = train_safe(m, p);
    INFO(name_of(algo) << ": J_R " << t.final_J_R << ", J_C " << t.final_J_C);
    REQUIRE(t.J_C.size() == 100);
    CHECK(t.J_R.front() == Approx(evaluate(m, uniform_policy(m)).J_R));
    CHECK(t.final_J_C <= t.threshold + 0.15);
    if (algo == SafeAlgorithm::MiceCpo) {
      CHECK(t.final_J_C <= t.threshold);
    } else {
      CHECK(t.final_J_R > t.J_R.front() + 0.3);
    }
    // Cumulative violations count the indicator.
    Index count = 0;
    for (std::size_t k = 0; k < t.violation.size(); ++k) {
      count += t.violation[k];
      CHECK(t.violations[k] == count);
      CHECK(t.violation[k] == (t.J_C[k] > t.threshold ? 1 : 0));
    }
  }
}

TEST_CASE("MICE variants violate no more often than the plain ones (measured, seed 0)", "[safe]") {
  // Measured on seeds 0-2 with the defaults: CPO 100 vs MICE-CPO 6 violations; PIDLag and
  // MICE-PIDLag 100 each (OmniSafe's PID gains are too slow for this cost scale).
  const Cmdp m = gridworld({});
  SafeTrainingParams p;
  auto violations = [&](SafeAlgorithm a) {
    p.algorithm = a;
    return train_safe(m, p).violations.back();
  };
  CHECK(violations(SafeAlgorithm::MiceCpo) < violations(SafeAlgorithm::Cpo));
  CHECK(violations(SafeAlgorithm::MicePidLag) <= violations(SafeAlgorithm::PidLag));
}

TEST_CASE("training is deterministic per seed and rejects bad settings", "[safe]") {
  const Cmdp m = gridworld({});
  SafeTrainingParams p;
  p.iterations = 8;
  p.algorithm = SafeAlgorithm::MicePidLag;
  const SafeTrainingTrace a = train_safe(m, p), b = train_safe(m, p);
  CHECK(a.J_C == b.J_C);
  CHECK(a.J_EI_estimated == b.J_EI_estimated);
  CHECK(a.lambda == b.lambda);
  CHECK(a.final_policy == b.final_policy);
  p.seed = 1;
  CHECK(train_safe(m, p).J_C_estimated != a.J_C_estimated);

  p.iterations = 0;
  CHECK_THROWS_AS(train_safe(m, p), InputError);
  p.iterations = 2;
  p.threshold = -1.0;
  CHECK_THROWS_AS(train_safe(m, p), InputError);
  p.threshold = INFINITY;
  CHECK_THROWS_AS(train_safe(m, p), InputError);
  p.threshold = 0.1;
  p.sampling.episodes = 0;
  CHECK_THROWS_AS(train_safe(m, p), InputError);
  CHECK_THROWS_AS(parse_enum<SafeAlgorithm>("ppo", "--algo"), InputError);
  CHECK(parse_enum<SafeAlgorithm>("mice-cpo", "--algo") == SafeAlgorithm::MiceCpo);
}
