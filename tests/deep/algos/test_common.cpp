// The machinery the algorithms share for data parallelism: averaging several gradients
// with one all-reduce, and the lockstep pass of several networks under several ranks.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "deep/algos/common.hpp"
#include "lib/thread_pool.hpp"

using namespace mice;
using namespace mice::deep;

namespace {

// A stand-in for `ranks` processes that all hold the same data but whose "sum" is an
// elementwise map that is not linear (x -> ranks x + x^2 / 8), so a value moved to the
// wrong offset or summed twice changes the result. Counts its all-reduces.
class FakeComm final : public Comm {
 public:
  explicit FakeComm(int ranks, bool identical) : ranks_(ranks), identical_(identical) {}
  int rank() const override { return 0; }
  int size() const override { return ranks_; }
  void allreduce_sum(double* data, Index n) override {
    ++calls;
    for (Index i = 0; i < n; ++i)
      data[i] = ranks_ * data[i] + (identical_ ? 0.0 : data[i] * data[i] / 8.0);
  }
  void allreduce_sum(float* data, Index n) override {
    ++float_calls;
    for (Index i = 0; i < n; ++i)
      data[i] =
          static_cast<float>(ranks_) * data[i] + (identical_ ? 0.0f : data[i] * data[i] / 8.0f);
  }
  void broadcast(double*, Index, int) override {}
  std::vector<std::string> allgather(const std::string& text) override {
    return std::vector<std::string>(static_cast<std::size_t>(ranks_), text);
  }
  [[noreturn]] void abort(int) override { throw std::runtime_error("abort"); }
  int calls = 0, float_calls = 0;

 private:
  int ranks_;
  bool identical_;
};

// A 12-step rollout of one environment with 2-dimensional observations.
RolloutBuffer make_buffer() {
  RolloutBuffer b(1, 12, 2, 1);
  for (Index t = 0; t < 12; ++t) {
    b.obs().row(t) << 0.3 * t - 1.0, std::cos(double(t));
    b.actions().row(t) << 0.1 * t;
    b.store(0, t, std::sin(0.7 * t), 0.2, t % 3 == 0 ? 1.0 : 0.0, 0.05 * t, 0.01 * t);
  }
  b.finish_path(0, 11, 0.0, 0.0, GaeParams{});
  return b;
}

Agent make_agent() {
  Agent agent;
  Rng init(11);
  agent.policy = GaussianPolicy(2, 1, GaussianPolicyParams{});
  agent.policy.init(init);
  agent.reward_critic = Critic(2);
  agent.cost_critic = Critic(2);
  agent.reward_critic.init(init);
  agent.cost_critic.init(init);
  agent.reward_opt = nn::Adam(agent.reward_critic.num_params(), nn::AdamParams{.lr = 1e-2});
  agent.cost_opt = nn::Adam(agent.cost_critic.num_params(), nn::AdamParams{.lr = 1e-2});
  return agent;
}

// Two passes of both critics through pass_networks on `comm` (4-row minibatches).
Agent train_critics(Comm& comm, ThreadPool& pool) {
  const RolloutBuffer b = make_buffer();
  Agent agent = make_agent();
  CriticTask reward(b, agent.reward_critic, 4), cost(b, agent.cost_critic, 4);
  const std::array<CriticKind, 2> kinds{CriticKind::kReward, CriticKind::kCost};
  const std::array<CriticTask*, 2> tasks{&reward, &cost};
  const std::array<Vec*, 2> grads{&critic_grad(agent, kinds[0]), &critic_grad(agent, kinds[1])};
  GradientExchange joint;
  Rng order(5);
  // pass_end: once per network and pass, after its last step (each network writes only
  // its own slot, so the threads do not race).
  std::array<int, 2> ends{};
  std::array<Index, 2> steps_at_end{};
  for (int pass = 0; pass < 2; ++pass) {
    reward.mb.shuffle(order);
    cost.mb.follow(reward.mb);
    pass_networks(
        pool, comm, 2, reward.mb.count(), grads, joint,
        [&](Index net, Index k) { critic_gradient(agent, kinds[net], b, *tasks[net], k); },
        [&](Index net) { critic_apply(agent, kinds[net], *tasks[net], 40.0); },
        [&](Index net) {
          ++ends[static_cast<std::size_t>(net)];
          steps_at_end[static_cast<std::size_t>(net)] = tasks[static_cast<std::size_t>(net)]->steps;
        });
    for (std::size_t net = 0; net < 2; ++net) {
      CHECK(ends[net] == pass + 1);
      CHECK(steps_at_end[net] == 3 * (pass + 1));
    }
  }
  CHECK(reward.steps == 6);
  CHECK(cost.steps == 6);
  return agent;
}

}  // namespace

TEST_CASE("average over ranks: one all-reduce of several gradients, each element in place") {
  Vec a(3), b(5), c(1);
  a << 1.0, -2.0, 3.5;
  b << 0.25, 8.0, -1.0, 0.0, 6.0;
  c << -4.0;
  // Independently: each element through the fake sum, then divided by the rank count.
  const auto expected = [](const Vec& v) {
    Vec e(v.size());
    for (Index i = 0; i < v.size(); ++i) e[i] = (3.0 * v[i] + v[i] * v[i] / 8.0) / 3.0;
    return e;
  };
  const Vec a1 = expected(a), b1 = expected(b), c1 = expected(c);
  FakeComm together(3, false);
  GradientExchange joint;
  const std::array<Vec*, 3> grads{&a, &b, &c};
  average_over_ranks(grads, joint, together);
  CHECK(together.calls == 1);
  CHECK(joint.joint.size() == 9);
  for (Index i = 0; i < 3; ++i) CHECK(a[i] == Approx(a1[i]).epsilon(1e-15));
  for (Index i = 0; i < 5; ++i) CHECK(b[i] == Approx(b1[i]).epsilon(1e-15));
  CHECK(c[0] == Approx(c1[0]).epsilon(1e-15));
  // One process: nothing is summed or scaled.
  Vec d = a;
  const std::array<Vec*, 1> one{&d};
  average_over_ranks(one, joint, serial_comm());
  CHECK(d == a);

  // In float: one float all-reduce (no double one), each element the map within float
  // rounding, and not the double result (0.1 and 1/3 are not floats).
  Vec p(2), q(1);
  p << 0.1, 1.0 / 3.0;
  q << -7.3;
  const Vec p1 = expected(p), q1 = expected(q);
  GradientExchange in_float{.in_float = true};
  const std::array<Vec*, 2> fgrads{&p, &q};
  FakeComm floats(3, false);
  average_over_ranks(fgrads, in_float, floats);
  CHECK(floats.calls == 0);
  CHECK(floats.float_calls == 1);
  CHECK(in_float.joint_f.size() == 3);
  for (Index i = 0; i < 2; ++i) {
    CHECK(p[i] == Approx(p1[i]).epsilon(1e-6));
    CHECK(p[i] != p1[i]);
  }
  CHECK(q[0] == Approx(q1[0]).epsilon(1e-6));
}

TEST_CASE("pass networks: ranks in lockstep take the steps of the threaded one-process pass") {
  // Every fake rank holds the same minibatch, so the average over ranks is the local
  // gradient and the lockstep pass must leave both critics exactly where the one-process
  // pass (each critic a task on a 2-thread pool) leaves them.
  ThreadPool pool(2);
  FakeComm ranks(2, true);
  const Agent threaded = train_critics(serial_comm(), pool);
  const Agent lockstep = train_critics(ranks, pool);
  CHECK(ranks.calls == 6);  // one all-reduce per minibatch for both critics
  CHECK(lockstep.reward_critic.params() == threaded.reward_critic.params());
  CHECK(lockstep.cost_critic.params() == threaded.cost_critic.params());
  CHECK(lockstep.reward_critic.params() != make_agent().reward_critic.params());
}
