// PID-Lagrangian PPO: OmniSafe's CPPOPID (docs/parity.md 3). Once per
// epoch the PID multiplier is updated from J_C; then PPO-clip on the mixed advantage
// (A_r - lambda A_c) / (1 + lambda), interleaved with both critics per minibatch, with
// an early stop of the whole epoch when the KL exceeds its target.
#pragma once

#include "deep/algos/common.hpp"
#include "lib/lagrange/pid_lagrange.hpp"

namespace mice::deep {

/// Settings. Defaults: OmniSafe's CPPOPID.yaml (docs/parity.md 3.1).
struct PidLagParams {
  int update_iters = 40;                 ///< full passes over the batch (update_iters)
  Index batch_size = 64;                 ///< minibatch (batch_size)
  double clip = 0.2;                     ///< PPO ratio clip (clip)
  double target_kl = 0.02;               ///< early-stop threshold on the summed KL (target_kl)
  bool kl_early_stop = true;             ///< kl_early_stop
  double entropy_coef = 0.0;             ///< entropy_coef
  double max_grad_norm = 40.0;           ///< clip of the actor and of each critic (max_grad_norm)
  double actor_lr = 3e-4;                ///< model_cfgs.actor.lr (Adam)
  bool linear_lr_decay = true;           ///< actor lr from actor_lr to 0 linearly over the epochs
  lagrange::PidLagrangeParams pid = {};  ///< lagrange_cfgs
};

/// The algorithm; its state is the PID controller and the actor's Adam.
class PidLag final : public Algorithm {
 public:
  explicit PidLag(const PidLagParams& params = {});
  void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
              LogRow& row) override;
  Json state() const override;
  void load_state(const Json& j, const std::string& where) override;
  const PidLagParams& params() const { return params_; }
  const lagrange::PidLagrange& pid() const { return pid_; }

 private:
  PidLagParams params_;
  lagrange::PidLagrange pid_;
  // The actor's step on minibatch k of mb_ (PPO-clip), in the two halves pass_networks
  // calls: the gradient into grad_, then the clipped Adam step.
  void actor_gradient(GaussianPolicy& pi, const RolloutBuffer& b, double lambda, Index k);
  void actor_apply(GaussianPolicy& pi);

  nn::Adam actor_opt_;
  PolicyWorkspace ws_;
  ChunkedBatch batch_;
  CriticTask reward_task_, cost_task_, cost2_task_;  // cost2: twin cost critic only
  Minibatches mb_;
  RowMat old_mean_;
  Vec adv_, logp_, weights_, grad_, old_log_std_, kl_;
  GradientExchange exchange_;  // the networks' gradients of a minibatch, all-reduced together
  double loss_pi_ = 0.0;       // summed actor losses of this update
  Index actor_steps_ = 0;
};

/// d/d(log pi_i) of the PPO-clip objective mean_i min(rho_i A_i, clip(rho_i) A_i) for
/// one sample (without the 1/N): rho A where the unclipped term is the minimum or the
/// ratio is inside the clip range, else 0.
double ppo_clip_weight(double ratio, double advantage, double clip);

}  // namespace mice::deep
