#include "deep/algos/cpo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "lib/error.hpp"

namespace mice::deep {

namespace {

constexpr double kEps = 1e-8;  // OmniSafe's guard in every division of the dual solve

// x projected on [lo, hi]. An empty interval (lo > hi) is handled as `projection`
// says; with kExcludeEmpty `dropped` is set and the value is meaningless.
double project(double x, double lo, double hi, CpoProjection projection, bool& dropped) {
  dropped = false;
  if (lo <= hi) return std::min(std::max(x, lo), hi);
  switch (projection) {
    case CpoProjection::kTorchClamp:
      return hi;
    case CpoProjection::kLowerEnd:
      return lo;
    case CpoProjection::kExcludeEmpty:
      dropped = true;
      return 0.0;
  }
  return 0.0;
}

}  // namespace

// docs/parity.md 2.2 steps 7-8: case selection, then the step of each case.
CpoDual cpo_dual(double q, double r_in, double s, double c, double delta, double b_dot_b,
                 CpoDualForm form, CpoProjection projection) {
  // The formulas below are written for r = -(reward gradient)^T H^-1 b (the loss
  // gradient's r); OmniSafe feeds them the reward gradient's r.
  const double r = form == CpoDualForm::kExact ? -r_in : r_in;
  CpoDual d;
  if (b_dot_b <= 1e-6 && c < 0) {
    d.optim_case = 4;
  } else {
    d.A = q - r * r / (s + kEps);
    d.B = 2.0 * delta - c * c / (s + kEps);
    if (c < 0 && d.B < 0)
      d.optim_case = 3;
    else if (c < 0)
      d.optim_case = 2;
    else if (d.B >= 0)
      d.optim_case = 1;
    else
      d.optim_case = 0;
  }

  // Cases 3 and 4: the whole trust region is feasible, a TRPO step on g.
  if (d.optim_case >= 3) {
    const double alpha = std::sqrt(2.0 * delta / (q + kEps));
    d.coef_x = alpha;
    d.lambda = 1.0 / alpha;
    return d;
  }

  // Case 0: infeasible and the trust region cannot reach the constraint: decrease the
  // cost as fast as the trust region allows.
  if (d.optim_case == 0) {
    d.nu = std::sqrt(2.0 * delta / (s + kEps));
    d.coef_p = -d.nu;
    return d;
  }

  // Cases 1 and 2: the two candidates of the dual, each on its interval.
  // (A >= 0 by Cauchy-Schwarz for exact H^-1; max guards the round-off.)
  const double lambda_a = std::sqrt(std::max(d.A, 0.0) / d.B);
  const double lambda_b = std::sqrt(q / (2.0 * delta));
  const double rho = r / (c + kEps);
  const double inf = std::numeric_limits<double>::infinity();
  bool drop_a = false, drop_b = false;
  double la, lb;
  if (c < 0) {
    la = project(lambda_a, 0.0, rho, projection, drop_a);
    lb = project(lambda_b, rho, inf, projection, drop_b);
  } else {
    la = project(lambda_a, rho, inf, projection, drop_a);
    lb = project(lambda_b, 0.0, rho, projection, drop_b);
  }
  const double fa = -0.5 * (d.A / (la + kEps) + d.B * la) - r * c / (s + kEps);
  const double fb = -0.5 * (q / (lb + kEps) + 2.0 * delta * lb);
  if (drop_a)
    d.lambda = lb;
  else if (drop_b)
    d.lambda = la;
  else
    d.lambda = fa >= fb ? la : lb;
  d.nu = std::max(0.0, d.lambda * c - r) / (s + kEps);
  d.coef_x = 1.0 / (d.lambda + kEps);
  d.coef_p = -d.nu / (d.lambda + kEps);
  return d;
}

Cpo::Cpo(const CpoParams& params) : params_(params) {
  if (!(params.target_kl > 0) || params.cg_iters < 1 || !(params.cg_damping >= 0) ||
      params.line_search_steps < 1 ||
      !(params.line_search_decay > 0 && params.line_search_decay < 1) || params.critic_iters < 0 ||
      params.critic_batch < 1 || !(params.max_grad_norm > 0))
    throw InputError("cpo parameters",
                     "need target_kl > 0, cg_iters >= 1, cg_damping >= 0, line_search_steps >= 1, "
                     "0 < line_search_decay < 1, critic_iters >= 0, critic_batch >= 1, "
                     "max_grad_norm > 0");
}

void Cpo::hvp(const GaussianPolicy& pi, const RowMat& obs, const Vec& v, Vec& out) {
  // The blocks hold the forward pass at theta_k since surrogates(): only tangents here;
  // each rank's rows give their share of the whole batch's F v.
  batch_.fisher_vector_product(*pool_, pi, obs, v, out, /*reuse_forward=*/true, n_total_);
  comm_->allreduce_sum(out);
  out += params_.cg_damping * v;
}

// OmniSafe's conjugate gradients (docs/parity.md 2.2 step 4): from x = 0, at most cg_iters
// iterations, stop when ||r|| < 1e-10, 1e-6 added to the denominators.
void Cpo::conjugate_gradient(const GaussianPolicy& pi, const RowMat& obs, const Vec& rhs, Vec& x) {
  x.setZero();
  cg_r_ = rhs;
  cg_d_ = rhs;
  double rr = cg_r_.squaredNorm();
  for (int i = 0; i < params_.cg_iters; ++i) {
    hvp(pi, obs, cg_d_, cg_z_);
    const double alpha = rr / (cg_d_.dot(cg_z_) + 1e-6);
    x += alpha * cg_d_;
    cg_r_ -= alpha * cg_z_;
    const double rr_new = cg_r_.squaredNorm();
    if (std::sqrt(rr_new) < 1e-10) break;
    cg_d_ = cg_r_ + (rr_new / (rr + 1e-6)) * cg_d_;
    rr = rr_new;
  }
}

void Cpo::surrogates(const GaussianPolicy& pi, const RolloutBuffer& b, double& lr, double& lc) {
  batch_.log_prob(*pool_, pi, b.obs(), b.actions(), logp_);
  weights_ = (logp_ - b.log_probs()).array().exp();  // importance ratios
  double sums[2] = {weights_.dot(b.adv_r()), weights_.dot(b.adv_c())};
  comm_->allreduce_sum(sums, 2);
  lr = sums[0] / static_cast<double>(n_total_);
  lc = sums[1] / static_cast<double>(n_total_);
}

// The mean KL over every rank's rows (per-row values in kl_).
double Cpo::mean_kl(const GaussianPolicy& pi, const RolloutBuffer& b) {
  batch_.kl(*pool_, pi, b.obs(), old_mean_, old_log_std_, kl_);
  return comm_->sum(kl_.sum()) / static_cast<double>(n_total_);
}

void Cpo::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                 LogRow& row) {
  if (ctx.pool == nullptr) throw InputError("cpo update", "needs a thread pool");
  pool_ = ctx.pool;
  comm_ = ctx.comm != nullptr ? ctx.comm : &serial_comm();
  ThreadPool& pool = *pool_;
  Comm& comm = *comm_;
  GaussianPolicy& pi = agent.policy;
  const Index n = b.size(), np = pi.num_params();
  n_total_ = static_cast<Index>(comm.sum(static_cast<double>(n)));
  if (batch_.max_rows() < n) {
    // Each rank's minibatch: its share of the critic minibatch, or all of it per rank.
    const Index local_batch =
        local_minibatch(params_.critic_batch, comm.size(), ctx.minibatch_per_rank);
    batch_ = ChunkedBatch(&pi, nullptr, n);
    reward_task_ = CriticTask(b, agent.reward_critic, local_batch);
    cost_task_ = CriticTask(b, agent.cost_critic, local_batch);
    if (agent.twin_cost) cost2_task_ = CriticTask(b, agent.cost_critic2, local_batch);
    old_mean_.resize(n, pi.act_dim());
    for (Vec* v : {&logp_, &weights_, &kl_, &scaled_}) v->setZero(n);
    for (Vec* v : {&g_, &bgrad_, &x_, &p_, &step_, &theta0_, &cg_r_, &cg_d_, &cg_z_, &hv_})
      v->setZero(np);
  }

  // Step 1-2: surrogates and their gradients at theta_k (ratio = 1 up to round-off).
  theta0_ = pi.params();
  old_log_std_ = pi.log_std();
  double lr_old, lc_old;
  surrogates(pi, b, lr_old, lc_old);
  batch_.mean(pool, pi, b.obs(), old_mean_);
  const double inv_n = 1.0 / static_cast<double>(n_total_);
  g_.setZero();
  scaled_ = weights_.cwiseProduct(b.adv_r()) * inv_n;
  batch_.log_prob_backward(pool, pi, b.actions(), scaled_, g_);
  comm.allreduce_sum(g_);
  bgrad_.setZero();
  scaled_ = weights_.cwiseProduct(b.adv_c()) * inv_n;
  batch_.log_prob_backward(pool, pi, b.actions(), scaled_, bgrad_);
  comm.allreduce_sum(bgrad_);

  // Steps 3-5: x = H^-1 g, p = H^-1 b, and the scalars of the dual.
  conjugate_gradient(pi, b.obs(), g_, x_);
  hvp(pi, b.obs(), x_, hv_);
  const double q = x_.dot(hv_);
  conjugate_gradient(pi, b.obs(), bgrad_, p_);
  const double r = g_.dot(p_), s = bgrad_.dot(p_);

  // Step 6: the constraint value c.
  double c = ctx.ep_cost - ctx.cost_limit;
  if (params_.cost_scale == CpoCostScale::kPerStep) c /= std::max(ctx.ep_len, 1.0);

  // Steps 7-8: dual solve, step direction.
  const CpoDual dual = cpo_dual(q, r, s, c, params_.target_kl, bgrad_.squaredNorm(), params_.dual,
                                params_.projection);
  step_ = dual.coef_x * x_ + dual.coef_p * p_;

  // Step 9: backtracking line search on the full batch.
  double frac = 1.0, accepted_frac = 0.0, kl = 0.0, lr_new = lr_old, lc_new = lc_old;
  int accepted_trial = -1;
  for (int k = 0; k < params_.line_search_steps; ++k, frac *= params_.line_search_decay) {
    pi.params() = theta0_ + frac * step_;
    double tr, tc;
    surrogates(pi, b, tr, tc);
    const double trial_kl = mean_kl(pi, b);
    const bool reward_ok = dual.optim_case <= 1 || tr - lr_old >= 0.0;
    const bool cost_ok = tc - lc_old <= std::max(-c, 0.0);
    if (std::isfinite(trial_kl) && reward_ok && cost_ok && trial_kl <= params_.target_kl) {
      accepted_frac = frac;
      accepted_trial = k;
      kl = trial_kl;
      lr_new = tr;
      lc_new = tc;
      break;
    }
  }
  pi.params() = theta0_ + accepted_frac * step_;

  // Step 10: critics, shuffled minibatches; the reward and the cost critic are
  // independent, so they train as two networks of one pass on the same order (two
  // threads, or one all-reduce per minibatch for both with several ranks).
  const std::array<CriticKind, 3> kinds{CriticKind::kReward, CriticKind::kCost, CriticKind::kCost2};
  const std::array<CriticTask*, 3> tasks{&reward_task_, &cost_task_, &cost2_task_};
  const std::array<Vec*, 3> grads{&critic_grad(agent, kinds[0]), &critic_grad(agent, kinds[1]),
                                  &critic_grad(agent, kinds[2])};
  const Index nets = 1 + cost_critic_tasks(agent);
  exchange_.in_float = agent.reward_critic.precision() == nn::Precision::kFloat;
  for (int it = 0; it < params_.critic_iters; ++it) {
    reward_task_.mb.shuffle(rng);
    cost_task_.mb.follow(reward_task_.mb);
    if (agent.twin_cost) cost2_task_.mb.follow(reward_task_.mb);
    pass_networks(
        pool, comm, nets, reward_task_.mb.count(), std::span(grads).first(nets), exchange_,
        [&](Index net, Index k) { critic_gradient(agent, kinds[net], b, *tasks[net], k); },
        [&](Index net) { critic_apply(agent, kinds[net], *tasks[net], params_.max_grad_norm); });
  }
  const Index steps = reward_task_.steps;
  const double loss_r = take_loss(reward_task_, comm), loss_c = take_loss(cost_task_, comm);
  const double loss_c2 = agent.twin_cost ? take_loss(cost2_task_, comm) : 0.0;

  // Log columns (OmniSafe's names where it has them).
  const double denom = std::max<double>(static_cast<double>(steps), 1.0);
  row.set("Train/KL", kl);
  row.set("Train/OptimCase", dual.optim_case);
  row.set("Train/LagrangeMultiplier", dual.lambda);
  row.set("Train/Nu", dual.nu);
  row.set("Misc/q", q);
  row.set("Misc/r", r);
  row.set("Misc/s", s);
  row.set("Misc/c", c);
  row.set("Misc/A", dual.A);
  row.set("Misc/B", dual.B);
  row.set("Misc/AcceptanceStep", accepted_trial + 1);
  row.set("Misc/StepFraction", accepted_frac);
  row.set("Misc/FinalStepNorm", accepted_frac * step_.norm());
  row.set("Misc/GradientNorm", g_.norm());
  row.set("Misc/CostGradientNorm", bgrad_.norm());
  row.set("Loss/SurrogateReward", lr_new - lr_old);
  row.set("Loss/SurrogateCost", lc_new - lc_old);
  row.set("Loss/RewardCritic", loss_r / denom);
  row.set("Loss/CostCritic", loss_c / denom);
  if (agent.twin_cost) row.set("Loss/CostCritic2", loss_c2 / denom);
}

}  // namespace mice::deep
