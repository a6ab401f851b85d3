// Tests for finite_cmdp/learning: the alias sampler against P, and the Q-learner against
// exact optima computed by policy iteration.
// Source: finite_cmdp/learning/qlearning.cpp, finite_cmdp/learning/sampler.cpp, and the
//   enumeration names of finite_cmdp and lib/cost_model (lib/params.hpp).
#include <catch2/catch.hpp>
#include <cmath>

#include <set>
#include <string>

#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/cpo.hpp"
#include "finite_cmdp/learning/experiments.hpp"
#include "finite_cmdp/learning/safe_training.hpp"
#include "finite_cmdp/optimal.hpp"
#include "finite_cmdp/solver.hpp"
#include "lib/error.hpp"
#include "tests/enum_names_check.hpp"

using namespace mice;
using namespace mice::cmdp;

namespace {

Cmdp small_garnet(Index branching, std::uint64_t seed = 1) {
  GarnetParams g;
  g.states = 20;
  g.actions = 3;
  g.branching = branching;
  g.seed = seed;
  g.threshold = 1.0;
  return garnet(g);
}

double sup_error(const RowMat& a, const RowMat& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("alias tables reproduce the rows of P", "[tabular]") {
  const Cmdp m = small_garnet(5);
  const AliasRows rows(m.P);
  double worst = 0.0;
  for (Index r = 0; r < m.P.rows(); ++r)
    for (Index s = 0; s < m.num_states; ++s)
      worst = std::max(worst, std::abs(rows.probability(r, s) - m.P.coeff(r, s)));
  REQUIRE(worst < 1e-9);

  // Empirical frequencies of one row within 5 standard errors.
  FastRng rng(3);
  const Index row = 7, draws = 400000;
  std::vector<double> freq(m.num_states, 0.0);
  for (Index i = 0; i < draws; ++i)
    freq[rows.sample(row, static_cast<std::uint32_t>(rng.next()))] += 1.0;
  for (Index s = 0; s < m.num_states; ++s) {
    const double p = m.P.coeff(row, s);
    REQUIRE(std::abs(freq[s] / draws - p) <= 5.0 * std::sqrt(p * (1 - p) / draws) + 1e-12);
  }
}

TEST_CASE("eq. 6 with the printed bootstrap on a deterministic model reaches Q*_C", "[tabular]") {
  // With one next state per pair, min_a' E_s' Q = E_s' min_a' Q, so the fixed point is Q*_C.
  const Cmdp m = small_garnet(1);
  QLearningParams p;
  p.schedule = StepSchedule::Constant;
  p.alpha = 1.0;
  p.target = TargetKind::Expected;
  QLearner learner(m, p);
  learner.run(20000);
  REQUIRE(sup_error(learner.Q(), min_cost(m).Q) < 1e-9);
}

TEST_CASE("sampled Q-learning with Robbins-Monro steps approaches Q*_C", "[tabular]") {
  const Cmdp m = small_garnet(4);
  QLearningParams p;
  p.power = 0.7;
  QLearner learner(m, p);
  const double initial = sup_error(learner.Q(), min_cost(m).Q);
  learner.run(3000000);
  REQUIRE(sup_error(learner.Q(), min_cost(m).Q) < initial / 30.0);
  for (std::int64_t n : learner.counts()) REQUIRE(n > 0);
  REQUIRE(learner.updates() == 3000000);
}

TEST_CASE("constant intrinsic table (gamma_I = 1) converges to Q* of c^E + h g", "[tabular]") {
  const Cmdp m = small_garnet(1);
  const RowMat g = random_intrinsic_table(m, 5);
  QLearningParams p;
  p.schedule = StepSchedule::Constant;
  p.alpha = 1.0;
  p.target = TargetKind::Expected;
  p.intrinsic = IntrinsicSource::Table;
  p.gamma_I = 1.0;
  p.h = 0.6;
  QLearner learner(m, p, &g);
  learner.run(20000);
  const RowMat qei = policy_iteration(m, m.C + 0.6 * g, Sense::Minimize).Q;
  REQUIRE(sup_error(learner.Q(), qei) < 1e-9);
  REQUIRE(sup_error(learner.Q(), min_cost(m).Q) > 0.1);
}

TEST_CASE("the learner is deterministic per seed", "[tabular]") {
  const Cmdp m = small_garnet(3);
  QLearningParams p;
  p.noise_std = 0.2;
  QLearner a(m, p), b(m, p);
  a.run(50000);
  b.run(50000);
  REQUIRE(a.Q() == b.Q());
  p.seed = 1;
  QLearner c(m, p);
  c.run(50000);
  REQUIRE(a.Q() != c.Q());
}

TEST_CASE("memory-driven intrinsic cost stays in [0, h/2] and is h/2 at episode starts",
          "[tabular]") {
  GridworldParams gp;
  const Cmdp m = gridworld(gp);
  MemorySource src;
  src.cost.capacity = 8;
  QLearningParams p;
  p.exploration = Exploration::Uniform;
  p.episode_length = 20;
  p.intrinsic = IntrinsicSource::Memory;
  p.gamma_I = 1.0;
  QLearner learner(m, p, nullptr, &src);
  struct Check {
    double h;
    Index T, seen = 0, bad = 0, starts_bad = 0;
    double smallest = 1.0;
    void operator()(const UpdateInfo& u, const QLearner&) {
      if (u.intrinsic < 0.0 || u.intrinsic > h / 2.0) ++bad;
      if (seen % T == 0 && u.intrinsic != h / 2.0) ++starts_bad;
      smallest = std::min(smallest, u.intrinsic);
      ++seen;
    }
  } check{p.h, p.episode_length};
  learner.run(20000, check);
  REQUIRE(check.bad == 0);
  REQUIRE(check.starts_bad == 0);
  REQUIRE(learner.memory_size() == 8);  // unsafe episodes filled the memory
  REQUIRE(check.smallest < p.h / 2.0);  // and made later prefixes differ from h/2
}

TEST_CASE("learner inputs are validated", "[tabular]") {
  const Cmdp m = small_garnet(2);
  auto build = [&](QLearningParams p) { QLearner l(m, p); };
  QLearningParams p;
  p.gamma_I = 0.0;
  REQUIRE_THROWS_AS(build(p), InputError);
  p.gamma_I = 1.5;
  REQUIRE_THROWS_AS(build(p), InputError);
  p = {};
  p.h = -1.0;
  REQUIRE_THROWS_AS(build(p), InputError);
  p = {};
  p.intrinsic = IntrinsicSource::Memory;  // needs trajectories
  REQUIRE_THROWS_AS(build(p), InputError);
  p = {};
  p.intrinsic = IntrinsicSource::Table;  // needs g
  REQUIRE_THROWS_AS(build(p), InputError);
  REQUIRE_THROWS_AS(parse_enum<Exploration>("greedy", "--exploration"), InputError);
}

TEST_CASE("the tabular and cost-model enumerations have distinct names that parse back",
          "[qlearning][params]") {
  test::check_enum_names<StepSchedule>();
  test::check_enum_names<Exploration>();
  test::check_enum_names<IntrinsicSource>();
  test::check_enum_names<DecayClock>();
  test::check_enum_names<TargetKind>();
  test::check_enum_names<SafeAlgorithm>();
  test::check_enum_names<TrustRegionMethod>();
  test::check_enum_names<CpoCase>();
  test::check_enum_names<SolverKind>();
  test::check_enum_names<cost::Variant>();
  test::check_enum_names<cost::Eviction>();
  test::check_enum_names<cost::ShortEntry>();
  test::check_enum_names<cost::Aggregate>();
  test::check_enum_names<cost::EmptyMemory>();
  test::check_enum_names<cost::Generator>();
  test::check_enum_names<cost::Reading>();
}

TEST_CASE("h and gamma_I have one default, shared by the cost model and the tabular learners",
          "[qlearning][params]") {
  const cost::IntrinsicDecay paper;
  CHECK(paper.h == 0.6);  // paper table 1
  CHECK(paper.gamma_I == 0.99);
  for (const cost::IntrinsicDecay& d :
       {cost::IntrinsicDecay(cost::CostModelParams{}), cost::IntrinsicDecay(QLearningParams{}),
        cost::IntrinsicDecay(Lemma2Params{}), cost::IntrinsicDecay(ConvergeParams{}),
        cost::IntrinsicDecay(UnderestimationParams{})}) {
    CHECK(d.h == paper.h);
    CHECK(d.gamma_I == paper.gamma_I);
  }
  // The cost model's keys reach the shared fields.
  cost::CostModelParams p;
  cost::set_key(p, "gamma_I", "0.5");
  CHECK(p.gamma_I == 0.5);
  CHECK(cost::to_json(p).at("h") == 0.6);
}
