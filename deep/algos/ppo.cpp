#include "deep/algos/ppo.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "lib/error.hpp"

namespace mice::deep {

double ppo_clip_weight(double ratio, double advantage, double clip) {
  // min(rho A, clip(rho) A) follows rho A (gradient rho A d log pi) unless the clipped
  // term is strictly smaller, which happens exactly when rho leaves the range on the
  // side where A would push it further.
  const bool clipped = advantage >= 0 ? ratio > 1.0 + clip : ratio < 1.0 - clip;
  return clipped ? 0.0 : ratio * advantage;
}

Ppo::Ppo(const PpoParams& params, std::unique_ptr<Multiplier> multiplier)
    : params_(params), multiplier_(std::move(multiplier)) {
  if (params.update_iters < 1 || params.batch_size < 1 || !(params.clip > 0) ||
      !(params.target_kl > 0) || !(params.entropy_coef >= 0) || !(params.max_grad_norm > 0) ||
      !(params.actor_lr > 0))
    throw InputError("ppo parameters",
                     "need update_iters >= 1, batch_size >= 1, clip > 0, target_kl > 0, "
                     "entropy_coef >= 0, max_grad_norm > 0, actor_lr > 0");
  if (multiplier_ == nullptr) throw InputError("ppo parameters", "needs a multiplier");
}

Json Ppo::state() const {
  return Json{{multiplier_->name(), multiplier_->state()},
              {"actor_opt", actor_opt_.num_params() > 0 ? actor_opt_.to_json() : Json()}};
}

void Ppo::load_state(const Json& j, const std::string& where) {
  const std::string key = multiplier_->name();
  if (!j.is_object() || !j.contains(key) || !j.contains("actor_opt"))
    throw InputError(where, "missing field '" + key + "' or 'actor_opt'");
  multiplier_->load_state(j.at(key), where + "." + key);
  if (!j.at("actor_opt").is_null())
    actor_opt_ = nn::Adam::from_json(j.at("actor_opt"), where + ".actor_opt");
}

// Minibatch k of the actor: the gradient of the PPO-clip loss
// -mean(min(rho A, clip(rho) A)) - entropy_coef H on the mixed advantage into grad_.
void Ppo::actor_gradient(GaussianPolicy& pi, const RolloutBuffer& b, double lambda, Index k) {
  const Index m = mb_.gather(b, k,
                             Minibatches::kObs | Minibatches::kAct | Minibatches::kLogp |
                                 Minibatches::kAdvR | Minibatches::kAdvC);
  auto logp = logp_.head(m);
  auto adv = adv_.head(m);
  auto w = weights_.head(m);
  adv = (mb_.adv_r.head(m) - lambda * mb_.adv_c.head(m)) / (1.0 + lambda);
  pi.log_prob(mb_.obs.topRows(m), mb_.act.topRows(m), ws_, logp);
  double objective = 0.0;
  for (Index i = 0; i < m; ++i) {
    const double ratio = std::exp(logp[i] - mb_.logp[i]);
    const double clipped = std::clamp(ratio, 1.0 - params_.clip, 1.0 + params_.clip);
    objective += std::min(ratio * adv[i], clipped * adv[i]);
    w[i] = -ppo_clip_weight(ratio, adv[i], params_.clip) / static_cast<double>(m);
  }
  loss_pi_ += -objective / static_cast<double>(m) - params_.entropy_coef * pi.entropy();
  grad_.setZero();
  pi.log_prob_backward(mb_.act.topRows(m), w, ws_, grad_);
  if (params_.entropy_coef > 0) pi.entropy_backward(-params_.entropy_coef, grad_);
}

// The actor's clipped Adam step on grad_.
void Ppo::actor_apply(GaussianPolicy& pi) {
  nn::clip_grad_norm(grad_, params_.max_grad_norm);
  actor_opt_.step(pi.params(), grad_);
  ++actor_steps_;
}

void Ppo::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                 LogRow& row) {
  if (ctx.pool == nullptr) throw InputError("ppo update", "needs a thread pool");
  ThreadPool& pool = *ctx.pool;
  Comm& comm = ctx.comm != nullptr ? *ctx.comm : serial_comm();
  GaussianPolicy& pi = agent.policy;
  const Index n = b.size();
  const double n_total = comm.sum(static_cast<double>(n));
  if (batch_.max_rows() < n) {
    // Each rank's minibatch: its share of the minibatch, or all of it per rank.
    const Index local_batch =
        local_minibatch(params_.batch_size, comm.size(), ctx.minibatch_per_rank);
    ws_ = pi.workspace(local_batch);
    batch_ = ChunkedBatch(&pi, nullptr, n);
    reward_task_ = CriticTask(b, agent.reward_critic, local_batch);
    cost_task_ = CriticTask(b, agent.cost_critic, local_batch);
    if (agent.twin_cost) cost2_task_ = CriticTask(b, agent.cost_critic2, local_batch);
    mb_ = Minibatches(b, local_batch);
    old_mean_.resize(n, pi.act_dim());
    kl_.setZero(n);
    for (Vec* v : {&adv_, &logp_, &weights_}) v->setZero(local_batch);
    grad_.setZero(pi.num_params());
  }
  if (actor_opt_.num_params() != pi.num_params())
    actor_opt_ = nn::Adam(pi.num_params(), nn::AdamParams{.lr = params_.actor_lr});

  // docs/parity.md 3.2: the multiplier from this epoch's J_C, before the policy update.
  multiplier_->update(ctx.ep_cost, ctx.cost_limit);
  const double lambda = multiplier_->lambda();

  // docs/parity.md 3.1: LinearLR from 1 to 0 over the run, stepped once per epoch.
  const double lr =
      params_.linear_lr_decay
          ? params_.actor_lr * (1.0 - static_cast<double>(ctx.epoch) / ctx.total_epochs)
          : params_.actor_lr;
  actor_opt_.set_lr(lr);

  // pi_old for the KL early stop.
  batch_.mean(pool, pi, b.obs(), old_mean_);
  old_log_std_ = pi.log_std();

  // docs/parity.md 3.3: per minibatch reward critic, cost critic, actor; KL after each pass. The
  // three networks do not read each other, so each pass runs them as networks of one
  // pass on the same order (on two threads: the actor, and the two critics; with several
  // ranks one all-reduce per minibatch for all three); the steps are those of the
  // interleaved loop. With one process the actor's thread computes the KL of its pass
  // (in the same blocks as on the pool) while the other finishes the critics, whose
  // pass is the longer one.
  const std::array<CriticKind, 3> kinds{CriticKind::kReward, CriticKind::kCost, CriticKind::kCost2};
  const std::array<CriticTask*, 3> tasks{&reward_task_, &cost_task_, &cost2_task_};
  const std::array<Vec*, 4> grads{&grad_, &critic_grad(agent, kinds[0]),
                                  &critic_grad(agent, kinds[1]), &critic_grad(agent, kinds[2])};
  const Index nets = 2 + cost_critic_tasks(agent);
  const bool single = comm.size() == 1;
  exchange_.in_float = pi.precision() == nn::Precision::kFloat;
  loss_pi_ = 0.0;
  actor_steps_ = 0;
  double kl = 0.0;
  int passes = 0;
  for (int it = 0; it < params_.update_iters; ++it) {
    mb_.shuffle(rng);
    reward_task_.mb.follow(mb_);
    cost_task_.mb.follow(mb_);
    if (agent.twin_cost) cost2_task_.mb.follow(mb_);
    pass_networks(
        pool, comm, nets, mb_.count(), std::span(grads).first(nets), exchange_,
        [&](Index net, Index k) {
          if (net == 0)
            actor_gradient(pi, b, lambda, k);
          else
            critic_gradient(agent, kinds[net - 1], b, *tasks[net - 1], k);
        },
        [&](Index net) {
          if (net == 0)
            actor_apply(pi);
          else
            critic_apply(agent, kinds[net - 1], *tasks[net - 1], params_.max_grad_norm);
        },
        [&](Index net) {
          if (net == 0 && single) batch_.kl(pi, b.obs(), old_mean_, old_log_std_, kl_);
        });
    ++passes;
    if (!single) batch_.kl(pool, pi, b.obs(), old_mean_, old_log_std_, kl_);
    kl = comm.sum(kl_.sum()) / n_total;  // the mean over every rank's rows
    if (params_.kl_early_stop && kl > params_.target_kl) break;
  }

  const double denom = std::max<double>(static_cast<double>(actor_steps_), 1.0);
  // Losses: the mean over the ranks of each rank's minibatch losses.
  const double loss_r = take_loss(reward_task_, comm), loss_c = take_loss(cost_task_, comm);
  const double loss_c2 = agent.twin_cost ? take_loss(cost2_task_, comm) : 0.0;
  loss_pi_ = comm.sum(loss_pi_) / static_cast<double>(comm.size());
  row.set("Train/KL", kl);
  row.set("Train/StopIter", passes);
  row.set("Train/LR", lr);
  multiplier_->log(row);
  row.set("Loss/Actor", loss_pi_ / denom);
  row.set("Loss/RewardCritic", loss_r / denom);
  if (agent.use_cost) row.set("Loss/CostCritic", loss_c / denom);
  if (agent.twin_cost) row.set("Loss/CostCritic2", loss_c2 / denom);
}

}  // namespace mice::deep
