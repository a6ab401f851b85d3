#include "deep/algos/trpo.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::deep {

Trpo::Trpo(const TrpoParams& params, std::unique_ptr<Multiplier> multiplier)
    : params_(params), multiplier_(std::move(multiplier)) {
  if (!(params.target_kl > 0) || params.cg_iters < 1 || !(params.cg_damping >= 0) ||
      params.line_search_steps < 1 ||
      !(params.line_search_decay > 0 && params.line_search_decay < 1) || params.critic_iters < 0 ||
      params.critic_batch < 1 || !(params.max_grad_norm > 0))
    throw InputError("trpo parameters",
                     "need target_kl > 0, cg_iters >= 1, cg_damping >= 0, line_search_steps >= 1, "
                     "0 < line_search_decay < 1, update_iters >= 0, batch_size >= 1, "
                     "max_grad_norm > 0");
  if (multiplier_ == nullptr) throw InputError("trpo parameters", "needs a multiplier");
}

Json Trpo::state() const { return Json{{multiplier_->name(), multiplier_->state()}}; }

void Trpo::load_state(const Json& j, const std::string& where) {
  const std::string key = multiplier_->name();
  if (!j.is_object() || !j.contains(key)) throw InputError(where, "missing field '" + key + "'");
  multiplier_->load_state(j.at(key), where + "." + key);
}

void Trpo::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                  LogRow& row) {
  GaussianPolicy& pi = agent.policy;
  ng_.begin(b, ctx, agent, params_.critic_batch);

  // lambda from this epoch's J_C, before the policy step (trpo_lag.py _update), and the
  // mixed advantage (A_r - lambda A_c) / (1 + lambda) (_compute_adv_surrogate).
  multiplier_->update(ctx.ep_cost, ctx.cost_limit);
  const double lambda = multiplier_->lambda();
  adv_ = (b.adv_r() - lambda * b.adv_c()) / (1.0 + lambda);
  const auto surrogate = [&](double lr, double lc) { return (lr - lambda * lc) / (1.0 + lambda); };

  // The surrogate and its gradient g at theta_k; x = H^-1 g; the step scaled so that its
  // quadratic KL is delta: sqrt(2 delta / (x^T H x + 1e-8)) x (trpo.py _update_actor).
  theta0_ = pi.params();
  double lr0, lc0;
  ng_.surrogates(pi, b, lr0, lc0);
  const double before = surrogate(lr0, lc0);
  ng_.remember_old(pi, b);
  ng_.surrogate_gradient(pi, b, adv_, g_);
  ng_.conjugate_gradient(pi, b.obs(), g_, params_.cg_iters, params_.cg_damping, x_);
  ng_.hvp(pi, b.obs(), x_, params_.cg_damping, hv_);
  const double xHx = x_.dot(hv_);
  const double alpha = std::sqrt(2.0 * params_.target_kl / (xHx + 1e-8));
  step_ = alpha * x_;

  // Backtracking (trpo.py _search_step_size): the first trial whose surrogate is finite
  // and not below L(theta_k) and whose mean KL is <= delta; none: no step.
  const Backtrack ls = ng_.backtrack(
      pi, b, theta0_, step_, params_.line_search_steps, params_.line_search_decay,
      [&](double tr, double tc, double trial_kl) {
        const double trial = surrogate(tr, tc);
        return std::isfinite(trial) && trial - before >= 0.0 && trial_kl <= params_.target_kl;
      });
  const double after = ls.trial >= 0 ? surrogate(ls.lr, ls.lc) : before;

  // The critics (natural_pg.py _update: after the actor).
  const CriticLosses loss =
      ng_.train_critics(agent, b, rng, params_.critic_iters, params_.max_grad_norm);

  // Log columns (OmniSafe's names where it has them).
  row.set("Train/KL", ls.kl);
  multiplier_->log(row);
  row.set("Misc/Alpha", alpha);
  row.set("Misc/xHx", xHx);
  row.set("Misc/AcceptanceStep", ls.trial + 1);
  row.set("Misc/StepFraction", ls.fraction);
  row.set("Misc/FinalStepNorm", ls.fraction * step_.norm());
  row.set("Misc/GradientNorm", g_.norm());
  row.set("Loss/Surrogate", after - before);
  row.set("Loss/RewardCritic", loss.reward);
  if (agent.use_cost) row.set("Loss/CostCritic", loss.cost);
  if (agent.twin_cost) row.set("Loss/CostCritic2", loss.cost2);
}

}  // namespace mice::deep
