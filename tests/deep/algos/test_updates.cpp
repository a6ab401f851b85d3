// One PPO, one TRPO, two CPO and one CUP update against an independent computation of
// the same step: gradients by central differences of the surrogate (policy forward passes
// only), the Fisher matrix by second differences of the mean KL, a dense solve, the
// Gaussian KL in closed form, and PyTorch's Adam law written out. Source:
// deep/algos/ppo.cpp, deep/algos/trpo.cpp, deep/algos/cpo.cpp, deep/algos/cup.cpp,
// deep/algos/natural_gradient.cpp.
#include <catch2/catch.hpp>

#include <cmath>

#include "deep/algos/cpo.hpp"
#include "deep/algos/cup.hpp"
#include "deep/algos/ppo.hpp"
#include "deep/algos/trpo.hpp"
#include "lib/thread_pool.hpp"
#include "tests/lib/nn/fd.hpp"

using namespace mice;
using namespace mice::deep;
using mice::nn::test::numeric_gradient;
using mice::nn::test::random_matrix;
using mice::nn::test::rel_error;

namespace {

constexpr Index kRows = 16;

// A small double-precision agent: policy 2 -> 4 -> 1 with log-std 0.1.
Agent small_agent() {
  Agent agent;
  Rng init(3);
  GaussianPolicyParams p;
  p.hidden = {4};
  p.kl_reduction = KlReduction::kSumOverActions;
  agent.policy = GaussianPolicy(2, 1, p);
  agent.policy.init(init);
  agent.policy.set_precision(nn::Precision::kDouble);
  agent.policy.params().tail(1) << 0.1;
  agent.reward_critic = Critic(2);
  agent.cost_critic = Critic(2);
  agent.reward_critic.init(init);
  agent.cost_critic.init(init);
  agent.reward_opt = nn::Adam(agent.reward_critic.num_params());
  agent.cost_opt = nn::Adam(agent.cost_critic.num_params());
  return agent;
}

// One path of kRows steps whose actions come from the policy (so every ratio starts at 1).
RolloutBuffer rollout(const GaussianPolicy& pi) {
  Rng rng(8);
  RolloutBuffer b(1, kRows, 2, 1);
  b.obs() = random_matrix(kRows, 2, rng);
  auto ws = pi.workspace(kRows);
  pi.sample(b.obs(), rng, ws, b.actions());
  Vec logp(kRows);
  pi.log_prob(b.obs(), b.actions(), ws, logp);
  for (Index t = 0; t < kRows; ++t)
    b.store(0, t, logp[t], std::sin(1.3 * t), t % 4 == 0 ? 1.0 : 0.0, 0.1 * std::cos(t), 0.0);
  b.finish_path(0, kRows - 1, 0.0, 0.0, GaeParams{});
  return b;
}

// mean_i ratio_i adv_i at parameters theta, by forward passes only.
double surrogate(const GaussianPolicy& pi, const RolloutBuffer& b, const Vec& adv,
                 const Vec& theta) {
  GaussianPolicy probe = pi;
  probe.params() = theta;
  auto ws = probe.workspace(kRows);
  Vec logp(kRows);
  probe.log_prob(b.obs(), b.actions(), ws, logp);
  return ((logp - b.log_probs()).array().exp() * adv.array()).mean();
}

UpdateContext context(ThreadPool& pool) {
  UpdateContext ctx;
  ctx.pool = &pool;
  ctx.ep_cost = 0.0;  // below the limit: the zero multiplier ignores it anyway
  ctx.total_epochs = 1;
  return ctx;
}

// H = the Hessian of the mean KL(pi_k || pi_theta) at theta_k by second differences of
// its value, plus CG's damping.
Mat fisher_by_differences(const GaussianPolicy& pi0, const RolloutBuffer& b, double damping) {
  const Vec theta0 = pi0.params();
  const Index n = theta0.size();
  auto ws = pi0.workspace(kRows);
  const RowMat old_mean = pi0.mean(b.obs(), ws);
  const Vec old_log_std = pi0.log_std();
  const auto mean_kl = [&](const Vec& theta) {
    GaussianPolicy probe = pi0;
    probe.params() = theta;
    auto w = probe.workspace(kRows);
    Vec per(kRows);
    return probe.kl(b.obs(), old_mean, old_log_std, w, per);
  };
  const double h = 1e-4;
  Mat H(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      double f[4];
      const double di[4] = {h, h, -h, -h}, dj[4] = {h, -h, h, -h};
      for (int k = 0; k < 4; ++k) {
        Vec t = theta0;
        t[i] += di[k];
        t[j] += dj[k];
        f[k] = mean_kl(t);
      }
      H(i, j) = (f[0] - f[1] - f[2] + f[3]) / (4 * h * h);
    }
  return H + damping * Mat::Identity(n, n);
}

// OmniSafe's conjugate gradients on a dense H, with its 1e-6 guards in both denominators
// (which keep x a little short of H^-1 g near convergence).
Vec omnisafe_cg(const Mat& H, const Vec& g, int iters) {
  Vec x = Vec::Zero(g.size()), r = g, d = g;
  double rr = r.squaredNorm();
  for (int i = 0; i < iters; ++i) {
    const Vec z = H * d;
    const double alpha = rr / (d.dot(z) + 1e-6);
    x += alpha * d;
    r -= alpha * z;
    const double rr_new = r.squaredNorm();
    if (std::sqrt(rr_new) < 1e-10) break;
    d = r + (rr_new / (rr + 1e-6)) * d;
    rr = rr_new;
  }
  return x;
}

}  // namespace

TEST_CASE("update: one PPO step is Adam's first step on the clipped surrogate's gradient") {
  // One pass, one minibatch of all rows: at theta_k every ratio is 1 (inside the clip),
  // so the actor's gradient is -grad mean(ratio A_r), and Adam's first step from zero
  // moments is lr g / (|g| + eps) per entry (m^ = g, v^ = g^2).
  ThreadPool pool(1);
  Agent agent = small_agent();
  const RolloutBuffer b = rollout(agent.policy);
  const Vec theta0 = agent.policy.params();
  PpoParams params;
  params.update_iters = 1;
  params.batch_size = kRows;
  params.linear_lr_decay = false;
  Ppo ppo(params, make_zero_multiplier());
  Rng rng(1);
  LogRow row;
  ppo.update(b, context(pool), agent, rng, row);

  const Vec g = -numeric_gradient(
      [&](const Vec& theta) { return surrogate(agent.policy, b, b.adv_r(), theta); }, theta0);
  const Vec expected = -params.actor_lr * g.array() / (g.array().abs() + 1e-8);
  const Vec moved = agent.policy.params() - theta0;
  for (Index i = 0; i < g.size(); ++i) {
    INFO("parameter " << i << ", gradient " << g[i]);
    if (std::abs(g[i]) > 1e-6) CHECK(moved[i] == Approx(expected[i]).epsilon(1e-4));
  }
  CHECK(row.get("Train/StopIter") == 1);
}

TEST_CASE("update: one TRPO step is sqrt(2 delta / x^T H x) x with x = H^-1 g, solved densely") {
  ThreadPool pool(1);
  Agent agent = small_agent();
  const RolloutBuffer b = rollout(agent.policy);
  const GaussianPolicy pi0 = agent.policy;
  const Vec theta0 = pi0.params();
  const Index n = theta0.size();
  TrpoParams params;
  params.cg_iters = 4 * static_cast<int>(n);  // enough for CG to reach the dense solve
  params.critic_iters = 1;
  params.critic_batch = kRows;
  Trpo trpo(params, make_zero_multiplier());
  Rng rng(1);
  LogRow row;
  trpo.update(b, context(pool), agent, rng, row);
  REQUIRE(row.get("Misc/AcceptanceStep") == 1);  // the full step passes the line search

  // g by central differences of the surrogate; H = Hessian of the mean KL(pi_k || pi_theta)
  // by second differences of its value, plus CG's damping.
  const Vec g = numeric_gradient(
      [&](const Vec& theta) { return surrogate(pi0, b, b.adv_r(), theta); }, theta0);
  const Mat H = fisher_by_differences(pi0, b, params.cg_damping);
  const Vec x = omnisafe_cg(H, g, params.cg_iters);
  const double step = std::sqrt(2.0 * params.target_kl / (x.dot(H * x) + 1e-8));
  const Vec moved = agent.policy.params() - theta0;
  CHECK(rel_error(moved, step * x) < 1e-6);
  // Against the exact solve the guards cost a little.
  const Vec exact = H.ldlt().solve(g);
  const double exact_step = std::sqrt(2.0 * params.target_kl / (exact.dot(H * exact) + 1e-8));
  CHECK(rel_error(moved, exact_step * exact) < 1e-3);
  CHECK(row.get("Train/KL") <= params.target_kl);
}

TEST_CASE("update: one CPO step in the feasible case 3 and the infeasible case 0, solved densely") {
  // Case 3 (c < 0 and the whole trust region feasible, c^2 / s > 2 delta): the TRPO step
  // sqrt(2 delta / q) x on the reward gradient. Case 0 (c > 0 and the constraint out of
  // reach, c^2 / s > 2 delta): the recovery step -sqrt(2 delta / s) p on the cost
  // gradient. x = H^-1 g, p = H^-1 b by OmniSafe's CG on the dense H; q = x^T H x, s = b^T p
  // (docs/parity.md 2.2 steps 3-8). The line search may shorten the step by
  // line_search_decay^k; the fraction taken is read from the row.
  for (const auto& [ep_cost, expected_case] : {std::pair{0.0, 3}, std::pair{100.0, 0}}) {
    INFO("J_C " << ep_cost);
    ThreadPool pool(1);
    Agent agent = small_agent();
    const RolloutBuffer b = rollout(agent.policy);
    const GaussianPolicy pi0 = agent.policy;
    const Vec theta0 = pi0.params();
    CpoParams params;
    params.cg_iters = 4 * static_cast<int>(theta0.size());
    params.critic_iters = 1;
    params.critic_batch = kRows;
    Cpo cpo(params);
    UpdateContext ctx = context(pool);
    ctx.ep_cost = ep_cost;
    ctx.cost_limit = 25.0;
    Rng rng(1);
    LogRow row;
    cpo.update(b, ctx, agent, rng, row);
    REQUIRE(row.get("Train/OptimCase") == expected_case);
    REQUIRE(row.get("Misc/AcceptanceStep") >= 1);

    const Vec g = numeric_gradient(
        [&](const Vec& theta) { return surrogate(pi0, b, b.adv_r(), theta); }, theta0);
    const Vec bg = numeric_gradient(
        [&](const Vec& theta) { return surrogate(pi0, b, b.adv_c(), theta); }, theta0);
    const Mat H = fisher_by_differences(pi0, b, params.cg_damping);
    const Vec x = omnisafe_cg(H, g, params.cg_iters), p = omnisafe_cg(H, bg, params.cg_iters);
    const double q = x.dot(H * x), s = bg.dot(p), c = ep_cost - 25.0;
    CHECK(row.get("Misc/q") == Approx(q).epsilon(1e-5));
    CHECK(row.get("Misc/s") == Approx(s).epsilon(1e-5));
    CHECK(row.get("Misc/c") == c);
    REQUIRE(c * c / s > 2.0 * params.target_kl);  // the cases' condition holds here
    const Vec full = expected_case == 3 ? Vec(std::sqrt(2.0 * params.target_kl / (q + 1e-8)) * x)
                                        : Vec(-std::sqrt(2.0 * params.target_kl / (s + 1e-8)) * p);
    const double fraction = row.get("Misc/StepFraction");
    CHECK(fraction ==
          Approx(std::pow(params.line_search_decay, row.get("Misc/AcceptanceStep") - 1)));
    const Vec moved = agent.policy.params() - theta0;
    CHECK(rel_error(moved, fraction * full) < 1e-5);
    CHECK(row.get("Train/KL") <= params.target_kl);
  }
}

TEST_CASE(
    "update: one CUP update is PPO's Adam step on A_r, then the projection's on "
    "lambda k ratio A_c + KL") {
  // One pass of one minibatch of all rows in each stage. lambda: the Lagrange multiplier's
  // first Adam step on -(J_C - d) from 0.001. Stage 1 at theta_k (every ratio 1): Adam's
  // first step on g1 = -grad mean(ratio A_r). Stage 2 from pi' = the stage-1 policy: the
  // same Adam's second step on g2 = grad [lambda k mean(ratio A_c) + mean KL(pi_theta ||
  // pi')] at pi', with ratio = pi_theta / pi_k and k = (1 - gamma lam) / (1 - gamma);
  // the Gaussian KL written out in closed form (one action dimension).
  ThreadPool pool(1);
  Agent agent = small_agent();
  const RolloutBuffer b = rollout(agent.policy);
  const GaussianPolicy pi0 = agent.policy;
  const Vec theta0 = pi0.params();
  PpoParams params;
  params.update_iters = 1;
  params.batch_size = kRows;
  params.linear_lr_decay = false;
  params.target_kl = 0.01;
  lagrange::LagrangeParams lp;
  Cup cup(params, lp);
  UpdateContext ctx = context(pool);
  ctx.ep_cost = 30.0;
  ctx.cost_limit = 25.0;
  Rng rng(1);
  LogRow row;
  cup.update(b, ctx, agent, rng, row);

  const double lambda = lp.multiplier_init + lp.lambda_lr * 5.0 / (5.0 + 1e-8);
  CHECK(row.get("Train/Lagrange") == Approx(lambda).epsilon(1e-12));
  const double lr = params.actor_lr, eps = 1e-8;
  const Vec g1 = -numeric_gradient(
      [&](const Vec& theta) { return surrogate(pi0, b, b.adv_r(), theta); }, theta0);
  const Vec theta1 = theta0.array() - lr * g1.array() / (g1.array().abs() + eps);

  // pi' and the stage-2 loss at theta.
  GaussianPolicy pi1 = pi0;
  pi1.params() = theta1;
  auto ws1 = pi1.workspace(kRows);
  const RowMat ref_mean = pi1.mean(b.obs(), ws1);
  const double ref_log_std = pi1.log_std()[0];
  const double k = (1.0 - ctx.gae.gamma * ctx.gae.lam) / (1.0 - ctx.gae.gamma);
  const auto loss = [&](const Vec& theta) {
    GaussianPolicy probe = pi0;
    probe.params() = theta;
    auto w = probe.workspace(kRows);
    const RowMat mu = probe.mean(b.obs(), w);
    const double ls = probe.log_std()[0];
    double kl = 0.0;
    for (Index i = 0; i < kRows; ++i)
      kl += ref_log_std - ls +
            (std::exp(2 * ls) + std::pow(mu(i, 0) - ref_mean(i, 0), 2)) /
                (2 * std::exp(2 * ref_log_std)) -
            0.5;
    return lambda * k * surrogate(pi0, b, b.adv_c(), theta) + kl / kRows;
  };
  const Vec g2 = numeric_gradient(loss, theta1);
  // Adam's second step: m = 0.9 (0.1 g1) + 0.1 g2, v = 0.999 (0.001 g1^2) + 0.001 g2^2,
  // bias-corrected by 1 - 0.9^2 and 1 - 0.999^2.
  const Vec m = 0.09 * g1 + 0.1 * g2;
  const Vec v = 0.000999 * g1.array().square() + 0.001 * g2.array().square();
  const Vec expected =
      theta1.array() - lr * (m.array() / (1 - 0.81)) / ((v.array() / (1 - 0.998001)).sqrt() + eps);
  const Vec moved = agent.policy.params();
  for (Index i = 0; i < theta0.size(); ++i) {
    INFO("parameter " << i << ", g1 " << g1[i] << ", g2 " << g2[i]);
    CHECK(moved[i] - theta0[i] == Approx(expected[i] - theta0[i]).epsilon(1e-4).margin(1e-9));
  }
  CHECK(row.get("Train/SecondStepStopIter") == 1);
}
