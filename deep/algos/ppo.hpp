// PPO-clip with a Lagrange multiplier (Schulman et al. 2017, eq. 7, on the mixed
// advantage of Ray et al. 2019): once per epoch the multiplier is updated from J_C; then
// PPO-clip on (A_r - lambda A_c) / (1 + lambda), interleaved with both critics per
// minibatch, with an early stop of the whole epoch when the KL exceeds its target.
// With the PID multiplier this is OmniSafe's CPPOPID (pidlag, docs/parity.md 3); with
// the Adam-trained one, its PPOLag (ppo-lag).
#pragma once

#include <memory>

#include "deep/algos/common.hpp"
#include "deep/algos/multiplier.hpp"

namespace mice::deep {

/// PPO's settings. Defaults: OmniSafe's CPPOPID.yaml (docs/parity.md 3.1), which PPOLag.yaml
/// repeats line for line (only lagrange_cfgs differ).
struct PpoParams {
  int update_iters = 40;        ///< full passes over the batch (update_iters)
  Index batch_size = 64;        ///< minibatch (batch_size)
  double clip = 0.2;            ///< PPO ratio clip (clip)
  double target_kl = 0.02;      ///< early-stop threshold on the summed KL (target_kl)
  bool kl_early_stop = true;    ///< kl_early_stop
  double entropy_coef = 0.0;    ///< entropy_coef
  double max_grad_norm = 40.0;  ///< clip of the actor and of each critic (max_grad_norm)
  double actor_lr = 3e-4;       ///< model_cfgs.actor.lr (Adam)
  bool linear_lr_decay = true;  ///< actor lr from actor_lr to 0 linearly over the epochs
};

/// The algorithm; its state is the multiplier and the actor's Adam.
class Ppo final : public Algorithm {
 public:
  /// Throws InputError naming the setting out of range.
  Ppo(const PpoParams& params, std::unique_ptr<Multiplier> multiplier);
  void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
              LogRow& row) override;
  Json state() const override;
  void load_state(const Json& j, const std::string& where) override;
  const PpoParams& params() const { return params_; }
  const Multiplier& multiplier() const { return *multiplier_; }
  /// The actor's Adam (CUP's second stage steps the same optimizer); sized at the first
  /// update.
  nn::Adam& actor_optimizer() { return actor_opt_; }

 private:
  PpoParams params_;
  std::unique_ptr<Multiplier> multiplier_;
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
