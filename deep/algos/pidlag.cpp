#include "deep/algos/pidlag.hpp"

#include <algorithm>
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

PidLag::PidLag(const PidLagParams& params) : params_(params), pid_(params.pid) {
  if (params.update_iters < 1 || params.batch_size < 1 || !(params.clip > 0) ||
      !(params.target_kl > 0) || !(params.entropy_coef >= 0) || !(params.max_grad_norm > 0) ||
      !(params.actor_lr > 0))
    throw InputError("pidlag parameters",
                     "need update_iters >= 1, batch_size >= 1, clip > 0, target_kl > 0, "
                     "entropy_coef >= 0, max_grad_norm > 0, actor_lr > 0");
}

Json PidLag::state() const {
  return Json{{"pid", pid_.to_json()},
              {"actor_opt", actor_opt_.num_params() > 0 ? actor_opt_.to_json() : Json()}};
}

void PidLag::load_state(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("pid") || !j.contains("actor_opt"))
    throw InputError(where, "missing field 'pid' or 'actor_opt'");
  pid_.load_json(j.at("pid"), where + ".pid");
  if (!j.at("actor_opt").is_null())
    actor_opt_ = nn::Adam::from_json(j.at("actor_opt"), where + ".actor_opt");
}

void PidLag::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                    LogRow& row) {
  GaussianPolicy& pi = agent.policy;
  const Index n = b.size();
  if (full_ws_.max_batch() < n) {
    ws_ = pi.workspace(params_.batch_size);
    full_ws_ = pi.workspace(n);
    cws_ = agent.reward_critic.workspace(params_.batch_size);
    mb_ = Minibatches(b, params_.batch_size);
    old_mean_.resize(n, pi.act_dim());
    kl_.setZero(n);
    for (Vec* v : {&adv_, &logp_, &weights_}) v->setZero(params_.batch_size);
    grad_.setZero(pi.num_params());
  }
  if (actor_opt_.num_params() != pi.num_params())
    actor_opt_ = nn::Adam(pi.num_params(), nn::AdamParams{.lr = params_.actor_lr});

  // Spec 3.2: the multiplier from this epoch's J_C, before the policy update.
  pid_.update(ctx.ep_cost, ctx.cost_limit);
  const double lambda = pid_.lambda();

  // Spec 3.1: LinearLR from 1 to 0 over the run, stepped once per epoch.
  const double lr =
      params_.linear_lr_decay
          ? params_.actor_lr * (1.0 - static_cast<double>(ctx.epoch) / ctx.total_epochs)
          : params_.actor_lr;
  actor_opt_.set_lr(lr);

  // pi_old for the KL early stop.
  old_mean_ = pi.mean(b.obs(), full_ws_);
  old_log_std_ = pi.log_std();

  // Spec 3.3: per minibatch reward critic, cost critic, actor; KL after each pass.
  double loss_r = 0.0, loss_c = 0.0, loss_pi = 0.0, kl = 0.0;
  Index steps = 0;
  int passes = 0;
  for (int it = 0; it < params_.update_iters; ++it) {
    mb_.shuffle(rng);
    for (Index k = 0; k < mb_.count(); ++k) {
      const Index m = mb_.gather(b, k);
      critic_steps(agent, mb_, m, cws_, params_.max_grad_norm, loss_r, loss_c);

      // PPO-clip loss -mean(min(rho A, clip(rho) A)) - entropy_coef H on the mixed advantage.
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
      loss_pi += -objective / static_cast<double>(m) - params_.entropy_coef * pi.entropy();
      grad_.setZero();
      pi.log_prob_backward(mb_.act.topRows(m), w, ws_, grad_);
      if (params_.entropy_coef > 0) pi.entropy_backward(-params_.entropy_coef, grad_);
      nn::clip_grad_norm(grad_, params_.max_grad_norm);
      actor_opt_.step(pi.params(), grad_);
      ++steps;
    }
    ++passes;
    kl = pi.kl(b.obs(), old_mean_, old_log_std_, full_ws_, kl_);
    if (params_.kl_early_stop && kl > params_.target_kl) break;
  }

  const double denom = std::max<double>(static_cast<double>(steps), 1.0);
  row.set("Train/KL", kl);
  row.set("Train/StopIter", passes);
  row.set("Train/LR", lr);
  row.set("Train/Lagrange", lambda);
  row.set("Train/PID_I", pid_.i_term());
  row.set("Train/PID_P", pid_.delta_p());
  row.set("Train/PID_CostEMA", pid_.cost_d());
  row.set("Loss/Actor", loss_pi / denom);
  row.set("Loss/RewardCritic", loss_r / denom);
  row.set("Loss/CostCritic", loss_c / denom);
}

}  // namespace mice::deep
