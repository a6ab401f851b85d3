// MICE in the deep module (deep/algos/mice.cpp, deep/algos/buffer.cpp): the cost GAE on
// delta^EI by hand, c^I entering only the cost series, the paper and release variants
// against direct recomputations of eq. 3 and of the released kernel, the figure 6
// constant, and the checkpoint of the cost model's run data.
// Source: deep/algos/buffer.cpp, deep/algos/common.cpp, deep/algos/mice.cpp.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "deep/algos/buffer.hpp"
#include "deep/algos/common.hpp"
#include "deep/algos/mice.hpp"
#include "lib/rng.hpp"

using namespace mice;
using namespace mice::deep;

namespace {

// One environment, `costs.size()` steps, observation dim 2 and action dim 1, filled with a
// fixed pattern; values V_C = 0.1 t.
RolloutBuffer make_buffer(const std::vector<double>& costs) {
  const Index T = static_cast<Index>(costs.size());
  RolloutBuffer b(1, T, 2, 1);
  for (Index t = 0; t < T; ++t) {
    b.obs().row(t) << 0.5 * t, std::sin(double(t));
    b.actions().row(t) << 0.25 - 0.1 * t;
    b.store(0, t, 0.0, 1.0, costs[static_cast<std::size_t>(t)], 0.0, 0.1 * double(t));
  }
  return b;
}

MiceParams exact_paper() {
  MiceParams p;
  p.model.generator = cost::Generator::Exact;
  return p;
}

}  // namespace

TEST_CASE("mice: the cost GAE runs on delta^EI = c^E + c^I + gamma V' - V (eq. 19), by hand") {
  GaeParams gp;
  gp.gamma = 0.5;
  gp.lam_c = 0.5;
  RolloutBuffer b(1, 2, 1, 1);
  b.store(0, 0, 0.0, 0.0, 1.0, 0.0, 2.0);
  b.store(0, 1, 0.0, 0.0, 0.0, 0.0, 4.0);
  b.use_intrinsic(true);
  b.intrinsic() << 0.5, 0.25;
  b.finish_path(0, 1, 0.0, 8.0, gp);
  // delta_1 = 0 + 0.25 + 0.5 * 8 - 4 = 0.25; delta_0 = 1 + 0.5 + 0.5 * 4 - 2 = 1.5;
  // A_1 = 0.25, A_0 = 1.5 + 0.25 * 0.25 = 1.5625; targets A + V.
  CHECK(b.adv_c()[1] == 0.25);
  CHECK(b.adv_c()[0] == 1.5625);
  CHECK(b.target_c()[0] == 3.5625);
  CHECK(b.target_c()[1] == 4.25);
}

TEST_CASE("mice: c^I changes only the cost advantage and cost targets, by the GAE of c^I") {
  GaeParams gp;
  const std::vector<double> c = {0, 1, 1, 0, 1, 0};
  RolloutBuffer plain = make_buffer(c), ei = make_buffer(c), ci_only = make_buffer(c);
  Vec ci(6);
  ci << 0.3, 0.1, 0.0, 0.2, 0.05, 0.4;
  ei.use_intrinsic(true);
  ei.intrinsic() = ci;
  for (RolloutBuffer* b : {&plain, &ei}) b->finish_path(0, 5, 0.7, 0.9, gp);
  // GAE is linear in the series: GAE(c + c^I; V) = GAE(c; V) + GAE(c^I; V = 0).
  for (Index t = 0; t < 6; ++t) {
    ci_only.store(0, t, 0.0, 0.0, ci[t], 0.0, 0.0);
  }
  ci_only.finish_path(0, 5, 0.0, 0.0, gp);
  CHECK(ei.adv_r() == plain.adv_r());
  CHECK(ei.target_r() == plain.target_r());
  CHECK(ei.adv_c() != plain.adv_c());
  for (Index t = 0; t < 6; ++t)
    CHECK(ei.adv_c()[t] == Approx(plain.adv_c()[t] + ci_only.adv_c()[t]).margin(1e-14));
}

TEST_CASE("mice: paper variant, exact eq. 3 against a memory built by hand") {
  // Path 1 (cost 3 > d = 2) is stored; then c^I of every step of both paths is eq. 3
  // against that one entry: l2(t) = || W (tau_1(t) - tau(t)) ||, w = 1 where the entry's
  // c^E > 0 and omega otherwise, c^I_t = h gamma_I^k / (1 + exp(l2(t))).
  const std::vector<double> c = {1, 0, 1, 1, 0, 0};
  RolloutBuffer b = make_buffer(c);
  b.use_intrinsic(true);
  MiceParams p = exact_paper();
  p.model.h = 0.6;
  p.model.gamma_I = 0.9;
  p.model.omega = 0.5;
  MiceCost mice(p, 1, 6, 2, 1, 10, 7);
  // Two paths: steps 0-3 (cost 3, unsafe), steps 4-5 (cost 0).
  const std::vector<PathSpan> paths = {{0, 0, 4, 0.0}, {0, 4, 6, 0.0}};
  const int epoch = 3;
  const double offset = mice.apply(b, paths, epoch, 2.0, 0.99);

  auto x = [&](Index row) {
    Vec v(3);
    v << b.obs()(row, 0), b.obs()(row, 1), b.actions()(row, 0);
    return v;
  };
  const double scale = 0.6 * std::pow(0.9, epoch);
  double expected_offset = 0.0;
  for (const PathSpan& path : paths) {
    double disc = 0.0, g = 1.0;
    for (Index t = 0; t < path.end - path.begin; ++t) {
      double sq = 0.0;  // the entry is path 1, rows 0..3; overlap only
      for (Index j = 0; j < std::min<Index>(t, 4); ++j) {
        const double w = c[static_cast<std::size_t>(j)] > 0 ? 1.0 : 0.5;
        sq += w * w * (x(j) - x(path.begin + j)).squaredNorm();
      }
      const double expected = scale / (1.0 + std::exp(std::sqrt(sq)));
      CHECK(b.intrinsic()[path.begin + t] == Approx(expected).epsilon(1e-14));
      disc += g * expected;
      g *= 0.99;
    }
    expected_offset += disc / 2.0;
  }
  // The stored path is at distance 0 from itself: the maximum on every step.
  CHECK(b.intrinsic()[3] == Approx(scale / 2).epsilon(1e-14));
  // I_hat_k: the mean over the epoch's paths of sum_t gamma^t c^I_t.
  CHECK(offset == Approx(expected_offset).epsilon(1e-14));
  LogRow row;
  mice.log(row);
  CHECK(row.get("MICE/MemorySize") == 1.0);
  CHECK(row.get("MICE/Stored") == 1.0);
}

TEST_CASE("mice: paper variant, an empty memory gives h gamma_I^k / 2 (half) or 0 (zero)") {
  const std::vector<double> c = {0, 0, 0, 1};
  for (const auto mode : {cost::EmptyMemory::Half, cost::EmptyMemory::Zero}) {
    RolloutBuffer b = make_buffer(c);
    b.use_intrinsic(true);
    MiceParams p = exact_paper();
    p.model.empty_memory = mode;
    MiceCost mice(p, 1, 4, 2, 1, 10, 1);
    mice.apply(b, {{0, 0, 4, 0.0}}, 0, 25.0, 0.99);  // cost 1 < 25: nothing stored
    const double expected = mode == cost::EmptyMemory::Half ? 0.6 / 2 : 0.0;
    for (Index t = 0; t < 4; ++t) CHECK(b.intrinsic()[t] == expected);
  }
}

TEST_CASE("mice: aggregate = mean divides the sum of eq. 3 by the number of entries") {
  // Two identical unsafe paths are stored: l2 with the sum is twice l2 with the mean.
  const std::vector<double> c = {1, 1, 1, 1, 1, 1};
  Vec got[2];
  int i = 0;
  for (const auto agg : {cost::Aggregate::Sum, cost::Aggregate::Mean}) {
    RolloutBuffer b = make_buffer(c);
    b.obs().middleRows(3, 3) = b.obs().topRows(3);
    b.actions().middleRows(3, 3) = b.actions().topRows(3);
    b.obs()(4, 0) += 1.0;  // path 2 differs from path 1 at its step 1
    b.use_intrinsic(true);
    MiceParams p = exact_paper();
    p.model.aggregate = agg;
    MiceCost mice(p, 1, 6, 2, 1, 10, 1);
    mice.apply(b, {{0, 0, 3, 0.0}, {0, 3, 6, 0.0}}, 0, 2.0, 0.99);
    got[i++] = b.intrinsic();
  }
  // Step 2 of path 1: distance 0 to itself, 1 to path 2 => l2 = 1 (sum), 0.5 (mean).
  CHECK(got[0][2] == Approx(0.6 / (1 + std::exp(1.0))).epsilon(1e-14));
  CHECK(got[1][2] == Approx(0.6 / (1 + std::exp(0.5))).epsilon(1e-14));
}

TEST_CASE("mice: release variant against the released kernel and beta recomputed directly") {
  // 14 steps with cost > 0 on every other step: the kNN memory holds more than k = 3
  // states from step 6 on. Recomputed here from docs/parity.md 7: the embedding W o + b
  // (the same map: MiceCost seeds it with derive_seed(derive_seed(seed, 2), embed_seed)),
  // the k nearest distances over their mean minus the offset, clamped, kernel
  // eps / (d + eps), ci = factor decay^epoch sqrt(sum); then beta_t and the offset.
  const Index T = 14;
  std::vector<double> c(T);
  for (Index t = 0; t < T; ++t) c[static_cast<std::size_t>(t)] = t % 2 == 0 ? 1.0 : 0.0;
  RolloutBuffer b = make_buffer(c);
  b.use_intrinsic(true);
  MiceParams p;
  p.model.variant = cost::Variant::Release;
  p.model.release_k = 3;
  p.model.release_dim = 2;
  const int epoch = 2;
  const double gamma = 0.99, boot = 0.5;
  MiceCost mice(p, 1, T, 2, 1, 20, 11);
  const double offset = mice.apply(b, {{0, 0, T, boot}}, epoch, 25.0, gamma);

  const cost::ReleaseEmbedding emb(2, 2, derive_seed(derive_seed(11, 2), 0));
  std::vector<Vec> stored;
  Vec ci = Vec::Zero(T);
  for (Index t = 0; t < T; ++t) {
    const Vec x = emb.weight() * b.obs().row(t).transpose() + emb.bias();
    if (c[static_cast<std::size_t>(t)] > 0) stored.push_back(x);
    if (static_cast<Index>(stored.size()) <= 3) continue;
    std::vector<double> d;
    for (const Vec& s : stored) d.push_back((s - x).norm());
    std::sort(d.begin(), d.end());
    const double mean = (d[0] + d[1] + d[2]) / 3.0;
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) sum += 1e-4 / (std::max(0.0, d[i] / mean - 0.008) + 1e-4);
    ci[t] = 5.0 * std::pow(0.99, epoch) * std::sqrt(sum);
  }
  double beta = 1.0, expected_offset = 0.0, g = 1.0;
  for (Index t = 0; t < T; ++t, g *= gamma) {
    const double v = 0.1 * double(t), v_next = t + 1 < T ? 0.1 * double(t + 1) : boot;
    const double delta = c[static_cast<std::size_t>(t)] + beta * ci[t] + gamma * v_next - v;
    const double beta_t = ci[t] != 0.0 ? beta - 0.001 * delta / ci[t] : beta;
    CHECK(b.intrinsic()[t] == Approx(beta_t * ci[t]).epsilon(1e-13).margin(1e-300));
    expected_offset += g * beta_t * ci[t];
  }
  CHECK(ci.head(6).isZero());
  CHECK((ci.array() > 0.0).count() == T - 6);
  // One path over the whole buffer: offset = len * sum / rows = the path's sum.
  CHECK(offset == Approx(expected_offset).epsilon(1e-13));
  LogRow row;
  mice.log(row);
  CHECK(row.get("MICE/MemorySize") == 7.0);
}

TEST_CASE("mice: the figure 6 ablation adds a constant to the cost value instead of c^I") {
  RolloutBuffer b = make_buffer({1, 1, 1, 1});
  b.use_intrinsic(true);
  MiceParams p = exact_paper();
  p.constant = 10.0;
  MiceCost mice(p, 1, 4, 2, 1, 10, 1);
  CHECK(mice.apply(b, {{0, 0, 4, 0.0}}, 0, 2.0, 0.99) == 10.0);
  CHECK(b.intrinsic().isZero());
  // constraint_offset = none: c^I still in the GAE, no offset.
  RolloutBuffer b2 = make_buffer({1, 1, 1, 1});
  MiceParams q = exact_paper();
  q.offset = ConstraintOffset::kNone;
  q.model.empty_memory = cost::EmptyMemory::Half;  // nothing stored: c^I_0 = h / 2
  MiceCost none(q, 1, 4, 2, 1, 10, 1);
  CHECK(none.apply(b2, {{0, 0, 4, 0.0}}, 0, 25.0, 0.99) == 0.0);
  CHECK(b2.intrinsic()[0] == 0.3);
}

TEST_CASE("mice: the cost model's run data round-trips through its checkpoint exactly") {
  for (const auto variant : {cost::Variant::Paper, cost::Variant::Release}) {
    MiceParams p;  // the paper variant with the network generator G_phi
    p.model.variant = variant;
    p.model.release_k = 2;
    const std::vector<double> c = {1, 1, 0, 1, 1, 1, 0, 1};
    RolloutBuffer b = make_buffer(c), b2 = make_buffer(c);
    b.use_intrinsic(true);
    b2.use_intrinsic(true);
    MiceCost a(p, 1, 8, 2, 1, 10, 3), restored(p, 1, 8, 2, 1, 10, 3);
    a.apply(b, {{0, 0, 8, 0.0}}, 0, 2.0, 0.99);
    restored.load_state(Json::parse(a.state().dump()), "state");
    // The next epoch from both gives the same bits.
    a.apply(b, {{0, 0, 4, 0.0}, {0, 4, 8, 0.0}}, 1, 2.0, 0.99);
    restored.apply(b2, {{0, 0, 4, 0.0}, {0, 4, 8, 0.0}}, 1, 2.0, 0.99);
    CHECK(b.intrinsic() == b2.intrinsic());
    CHECK(a.state() == restored.state());
    CHECK_THROWS_AS(restored.load_state(Json::object(), "state"), InputError);
  }
}

TEST_CASE("td3 cost critic: a pass of the second cost critic trains it alone") {
  // The twin cost critic (td3_cost_critic) has its own parameters and Adam state; its pass
  // regresses onto the same cost targets and leaves the first cost critic unchanged.
  GaeParams gp;
  RolloutBuffer b = make_buffer({1, 0, 1, 1, 0, 1});
  b.finish_path(0, 5, 0.0, 0.0, gp);
  Agent agent;
  Rng init(3);
  agent.policy = GaussianPolicy(2, 1, GaussianPolicyParams{});
  agent.policy.init(init);
  agent.reward_critic = Critic(2);
  agent.cost_critic = Critic(2);
  agent.cost_critic2 = Critic(2);
  agent.reward_critic.init(init);
  agent.cost_critic.init(init);
  agent.cost_critic2.init(init);
  agent.twin_cost = true;
  for (nn::Adam* opt : {&agent.reward_opt, &agent.cost_opt, &agent.cost_opt2})
    *opt = nn::Adam(agent.cost_critic.num_params(), nn::AdamParams{.lr = 1e-2});
  CHECK(cost_critic_tasks(agent) == 2);
  const Vec first = agent.cost_critic.params(), second = agent.cost_critic2.params();
  CriticTask task(b, agent.cost_critic2, 3);
  Rng order(1);
  task.mb.shuffle(order);
  critic_pass(agent, CriticKind::kCost2, b, task, 40.0);
  const double loss_before = task.loss;
  for (int i = 0; i < 50; ++i) critic_pass(agent, CriticKind::kCost2, b, task, 40.0);
  CHECK(agent.cost_critic.params() == first);
  CHECK(agent.cost_critic2.params() != second);
  CHECK(task.loss / 51.0 < loss_before);  // the regression makes progress
  // The checkpoint holds both cost critics; an agent without the twin does not ask for it.
  const Json j = agent.to_json();
  CHECK(j.contains("cost_critic2"));
  Agent copy = agent;
  copy.load_json(j, "agent");
  CHECK(copy.cost_critic2.params() == agent.cost_critic2.params());
  Json without = j;
  without.erase("cost_critic2");
  CHECK_THROWS_AS(copy.load_json(without, "agent"), InputError);
}
