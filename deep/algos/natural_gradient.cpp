#include "deep/algos/natural_gradient.hpp"

#include <array>
#include <cmath>

namespace mice::deep {

void NaturalGradient::begin(const RolloutBuffer& b, const UpdateContext& ctx, const Agent& agent,
                            Index critic_batch) {
  if (ctx.pool == nullptr) throw InputError("natural gradient update", "needs a thread pool");
  pool_ = ctx.pool;
  comm_ = ctx.comm != nullptr ? ctx.comm : &serial_comm();
  const Index n = b.size();
  n_total_ = static_cast<Index>(comm_->sum(static_cast<double>(n)));
  if (batch_.max_rows() >= n) return;
  // Each rank's minibatch: its share of the critic minibatch, or all of it per rank.
  const Index local_batch = local_minibatch(critic_batch, comm_->size(), ctx.minibatch_per_rank);
  const GaussianPolicy& pi = agent.policy;
  batch_ = ChunkedBatch(&pi, nullptr, n);
  reward_task_ = CriticTask(b, agent.reward_critic, local_batch);
  cost_task_ = CriticTask(b, agent.cost_critic, local_batch);
  if (agent.twin_cost) cost2_task_ = CriticTask(b, agent.cost_critic2, local_batch);
  old_mean_.resize(n, pi.act_dim());
  for (Vec* v : {&logp_, &ratios_, &kl_, &scaled_}) v->setZero(n);
  for (Vec* v : {&cg_r_, &cg_d_, &cg_z_}) v->setZero(pi.num_params());
}

void NaturalGradient::remember_old(const GaussianPolicy& pi, const RolloutBuffer& b) {
  old_log_std_ = pi.log_std();
  batch_.mean(*pool_, pi, b.obs(), old_mean_);
}

void NaturalGradient::surrogates(const GaussianPolicy& pi, const RolloutBuffer& b, double& lr,
                                 double& lc) {
  batch_.log_prob(*pool_, pi, b.obs(), b.actions(), logp_);
  ratios_ = (logp_ - b.log_probs()).array().exp();
  double sums[2] = {ratios_.dot(b.adv_r()), ratios_.dot(b.adv_c())};
  comm_->allreduce_sum(sums, 2);
  lr = sums[0] / static_cast<double>(n_total_);
  lc = sums[1] / static_cast<double>(n_total_);
}

void NaturalGradient::surrogate_gradient(const GaussianPolicy& pi, const RolloutBuffer& b,
                                         const Vec& adv, Vec& grad) {
  // d/d theta mean(ratio adv) = sum_i ratio_i adv_i / N d log pi_i.
  grad.setZero(pi.num_params());
  scaled_ = ratios_.cwiseProduct(adv) * (1.0 / static_cast<double>(n_total_));
  batch_.log_prob_backward(*pool_, pi, b.actions(), scaled_, grad);
  comm_->allreduce_sum(grad);
}

double NaturalGradient::mean_kl(const GaussianPolicy& pi, const RolloutBuffer& b) {
  batch_.kl(*pool_, pi, b.obs(), old_mean_, old_log_std_, kl_);
  return comm_->sum(kl_.sum()) / static_cast<double>(n_total_);
}

void NaturalGradient::hvp(const GaussianPolicy& pi, const RowMat& obs, const Vec& v, double damping,
                          Vec& out) {
  // The blocks hold the forward pass at theta_k since surrogates(): only tangents here;
  // each rank's rows give their share of the whole batch's F v.
  batch_.fisher_vector_product(*pool_, pi, obs, v, out, /*reuse_forward=*/true, n_total_);
  comm_->allreduce_sum(out);
  out += damping * v;
}

void NaturalGradient::conjugate_gradient(const GaussianPolicy& pi, const RowMat& obs,
                                         const Vec& rhs, int iters, double damping, Vec& x) {
  x.setZero(rhs.size());
  cg_r_ = rhs;
  cg_d_ = rhs;
  double rr = cg_r_.squaredNorm();
  for (int i = 0; i < iters; ++i) {
    hvp(pi, obs, cg_d_, damping, cg_z_);
    const double alpha = rr / (cg_d_.dot(cg_z_) + 1e-6);
    x += alpha * cg_d_;
    cg_r_ -= alpha * cg_z_;
    const double rr_new = cg_r_.squaredNorm();
    if (std::sqrt(rr_new) < 1e-10) break;
    cg_d_ = cg_r_ + (rr_new / (rr + 1e-6)) * cg_d_;
    rr = rr_new;
  }
}

CriticLosses NaturalGradient::train_critics(Agent& agent, const RolloutBuffer& b, Rng& rng,
                                            int iters, double max_grad_norm) {
  // The reward and the cost critic are independent, so they train as two networks of one
  // pass on the same order (two threads, or one all-reduce per minibatch for both with
  // several ranks).
  const std::array<CriticKind, 3> kinds{CriticKind::kReward, CriticKind::kCost, CriticKind::kCost2};
  const std::array<CriticTask*, 3> tasks{&reward_task_, &cost_task_, &cost2_task_};
  const std::array<Vec*, 3> grads{&critic_grad(agent, kinds[0]), &critic_grad(agent, kinds[1]),
                                  &critic_grad(agent, kinds[2])};
  const Index nets = 1 + cost_critic_tasks(agent);
  exchange_.in_float = agent.reward_critic.precision() == nn::Precision::kFloat;
  for (int it = 0; it < iters; ++it) {
    reward_task_.mb.shuffle(rng);
    cost_task_.mb.follow(reward_task_.mb);
    if (agent.twin_cost) cost2_task_.mb.follow(reward_task_.mb);
    pass_networks(
        *pool_, *comm_, nets, reward_task_.mb.count(), std::span(grads).first(nets), exchange_,
        [&](Index net, Index k) { critic_gradient(agent, kinds[net], b, *tasks[net], k); },
        [&](Index net) { critic_apply(agent, kinds[net], *tasks[net], max_grad_norm); });
  }
  const double denom = std::max<double>(static_cast<double>(reward_task_.steps), 1.0);
  CriticLosses out;
  out.reward = take_loss(reward_task_, *comm_) / denom;
  out.cost = take_loss(cost_task_, *comm_) / denom;
  if (agent.twin_cost) out.cost2 = take_loss(cost2_task_, *comm_) / denom;
  return out;
}

}  // namespace mice::deep
