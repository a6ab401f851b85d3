#include "deep/algos/cup.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::deep {

Cup::Cup(const PpoParams& ppo, const lagrange::LagrangeParams& lagrange)
    : params_(ppo), improve_(ppo, make_zero_multiplier()), lagrange_(lagrange) {}

Json Cup::state() const {
  return Json{{"improve", improve_.state()}, {"lagrange", lagrange_.to_json()}};
}

void Cup::load_state(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("improve") || !j.contains("lagrange"))
    throw InputError(where, "missing field 'improve' or 'lagrange'");
  improve_.load_state(j.at("improve"), where + ".improve");
  lagrange_.load_json(j.at("lagrange"), where + ".lagrange");
}

double Cup::projection_step(GaussianPolicy& pi, const RolloutBuffer& b, double lambda_k, Index k) {
  const Index m = mb_.gather(
      b, k, Minibatches::kObs | Minibatches::kAct | Minibatches::kLogp | Minibatches::kAdvC);
  const std::span<const Index> rows = mb_.rows(k);
  for (Index i = 0; i < m; ++i)
    ref_mean_.row(i) = ref_mean_all_.row(rows[static_cast<std::size_t>(i)]);
  const auto obs = mb_.obs.topRows(m), act = mb_.act.topRows(m);
  const auto ref = ref_mean_.topRows(m);
  auto logp = logp_.head(m), w = weights_.head(m), kl = kl_rows_.head(m);
  const double inv_m = 1.0 / static_cast<double>(m);

  // d/d theta of mean(lambda k ratio A_c): weights lambda k ratio A_c / m on d log pi.
  grad_.setZero();
  pi.log_prob(obs, act, ws_, logp);
  double cost_term = 0.0;
  for (Index i = 0; i < m; ++i) {
    const double ratio = std::exp(logp[i] - mb_.logp[i]);
    cost_term += lambda_k * ratio * mb_.adv_c[i];
    w[i] = lambda_k * ratio * mb_.adv_c[i] * inv_m;
  }
  pi.log_prob_backward(act, w, ws_, grad_);
  // The KL term KL(pi_theta || pi'), its gradient of the mean.
  const double kl_mean = pi.reverse_kl(obs, ref, ref_log_std_, ws_, kl);
  pi.reverse_kl_backward(ref, ref_log_std_, inv_m, ws_, grad_);
  nn::clip_grad_norm(grad_, params_.max_grad_norm);
  improve_.actor_optimizer().step(pi.params(), grad_);
  return cost_term * inv_m + kl_mean;
}

void Cup::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                 LogRow& row) {
  if (ctx.comm != nullptr && ctx.comm->size() > 1)
    throw InputError("cup update", "runs in one process (mpirun is refused for cup)");
  if (ctx.pool == nullptr) throw InputError("cup update", "needs a thread pool");
  GaussianPolicy& pi = agent.policy;
  const Index n = b.size();
  if (batch_.max_rows() < n) {
    batch_ = ChunkedBatch(&pi, nullptr, n);
    mb_ = Minibatches(b, params_.batch_size);
    ws_ = pi.workspace(params_.batch_size);
    ref_mean_all_.resize(n, pi.act_dim());
    ref_mean_.resize(params_.batch_size, pi.act_dim());
    for (Vec* v : {&logp_, &weights_, &kl_rows_}) v->setZero(params_.batch_size);
    kl_all_.setZero(n);
    grad_.setZero(pi.num_params());
  }

  // lambda from this epoch's J_C, before the policy update (cup.py _update).
  lagrange_.update(ctx.ep_cost, ctx.cost_limit);
  const double lambda = lagrange_.lambda();

  // Stage 1: PPO on A_r with the critics (its columns: Train/KL, Train/StopIter, losses).
  improve_.update(b, ctx, agent, rng, row);

  // Stage 2: the projection from pi' = the policy after stage 1.
  batch_.mean(*ctx.pool, pi, b.obs(), ref_mean_all_);
  ref_log_std_ = pi.log_std();
  const double coef = (1.0 - ctx.gae.gamma * ctx.gae.lam) / (1.0 - ctx.gae.gamma);
  double loss = 0.0, kl = 0.0;
  Index steps = 0;
  int passes = 0;
  for (int it = 0; it < params_.update_iters; ++it) {
    mb_.shuffle(rng);
    for (Index k = 0; k < mb_.count(); ++k, ++steps)
      loss += projection_step(pi, b, lambda * coef, k);
    ++passes;
    kl = batch_.kl(*ctx.pool, pi, b.obs(), ref_mean_all_, ref_log_std_, kl_all_);
    if (params_.kl_early_stop && kl > params_.target_kl) break;
  }
  row.set("Train/Lagrange", lambda);
  row.set("Train/SecondStepStopIter", passes);
  row.set("Train/SecondStepKL", kl);
  row.set("Loss/Loss_pi_c", steps > 0 ? loss / static_cast<double>(steps) : 0.0);
}

}  // namespace mice::deep
