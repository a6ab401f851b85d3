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

void Cpo::update(const RolloutBuffer& b, const UpdateContext& ctx, Agent& agent, Rng& rng,
                 LogRow& row) {
  GaussianPolicy& pi = agent.policy;
  ng_.begin(b, ctx, agent, params_.critic_batch);

  // Step 1-2: surrogates and their gradients at theta_k (ratio = 1 up to round-off).
  theta0_ = pi.params();
  double lr_old, lc_old;
  ng_.surrogates(pi, b, lr_old, lc_old);
  ng_.remember_old(pi, b);
  ng_.surrogate_gradient(pi, b, b.adv_r(), g_);
  ng_.surrogate_gradient(pi, b, b.adv_c(), bgrad_);

  // Steps 3-5: x = H^-1 g, p = H^-1 b, and the scalars of the dual.
  const int cg = params_.cg_iters;
  const double damping = params_.cg_damping;
  ng_.conjugate_gradient(pi, b.obs(), g_, cg, damping, x_);
  ng_.hvp(pi, b.obs(), x_, damping, hv_);
  const double q = x_.dot(hv_);
  ng_.conjugate_gradient(pi, b.obs(), bgrad_, cg, damping, p_);
  const double r = g_.dot(p_), s = bgrad_.dot(p_);

  // Step 6: the constraint value c.
  double c = ctx.ep_cost - ctx.cost_limit;
  if (params_.cost_scale == CpoCostScale::kPerStep) c /= std::max(ctx.ep_len, 1.0);

  // Steps 7-8: dual solve, step direction.
  const CpoDual dual = cpo_dual(q, r, s, c, params_.target_kl, bgrad_.squaredNorm(), params_.dual,
                                params_.projection);
  step_ = dual.coef_x * x_ + dual.coef_p * p_;

  // Step 9: backtracking line search on the full batch: the reward surrogate may not fall
  // (cases 2-4), the cost surrogate may rise by at most max(-c, 0), KL <= delta.
  const Backtrack ls = ng_.backtrack(
      pi, b, theta0_, step_, params_.line_search_steps, params_.line_search_decay,
      [&](double tr, double tc, double trial_kl) {
        const bool reward_ok = dual.optim_case <= 1 || tr - lr_old >= 0.0;
        const bool cost_ok = tc - lc_old <= std::max(-c, 0.0);
        return std::isfinite(trial_kl) && reward_ok && cost_ok && trial_kl <= params_.target_kl;
      });
  const bool moved = ls.trial >= 0;
  const double lr_new = moved ? ls.lr : lr_old, lc_new = moved ? ls.lc : lc_old;

  // Step 10: the critics.
  const CriticLosses loss =
      ng_.train_critics(agent, b, rng, params_.critic_iters, params_.max_grad_norm);

  // Log columns (OmniSafe's names where it has them).
  row.set("Train/KL", ls.kl);
  row.set("Train/OptimCase", dual.optim_case);
  row.set("Train/LagrangeMultiplier", dual.lambda);
  row.set("Train/Nu", dual.nu);
  row.set("Misc/q", q);
  row.set("Misc/r", r);
  row.set("Misc/s", s);
  row.set("Misc/c", c);
  row.set("Misc/A", dual.A);
  row.set("Misc/B", dual.B);
  row.set("Misc/AcceptanceStep", ls.trial + 1);
  row.set("Misc/StepFraction", ls.fraction);
  row.set("Misc/FinalStepNorm", ls.fraction * step_.norm());
  row.set("Misc/GradientNorm", g_.norm());
  row.set("Misc/CostGradientNorm", bgrad_.norm());
  row.set("Loss/SurrogateReward", lr_new - lr_old);
  row.set("Loss/SurrogateCost", lc_new - lc_old);
  row.set("Loss/RewardCritic", loss.reward);
  row.set("Loss/CostCritic", loss.cost);
  if (agent.twin_cost) row.set("Loss/CostCritic2", loss.cost2);
}

}  // namespace mice::deep
