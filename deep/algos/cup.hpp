// Constrained Update Projection (Yang et al. 2022, "Constrained Update Projection Approach
// to Safe Policy Optimization", algorithm 1) as OmniSafe's CUP runs it
// (PKU-Alignment/omnisafe@15603dd7 omnisafe/algorithms/on_policy/first_order/cup.py):
// lambda from J_C by the Adam-trained Lagrange multiplier (clamped to [0, 2], CUP.yaml);
// stage 1, performance improvement: a PPO-clip update on A_r alone, with both critics
// and the KL early stop (cup.py calls PPO's _update); stage 2, projection: from the
// policy pi' stage 1 reached, minibatch steps of the same actor optimizer on
//   L(theta) = mean(lambda k ratio A_c + KL(pi_theta || pi')),  k = (1 - gamma lam) / (1 - gamma),
// ratio = pi_theta / pi_k (the behaviour policy), KL summed over the action dimensions;
// after each pass the mean KL(pi' || pi_theta), stopping the passes above target_kl.
#pragma once

#include "deep/algos/common.hpp"
#include "deep/algos/ppo.hpp"
#include "lib/lagrange/lagrange.hpp"

namespace mice::deep {

/// The algorithm; its state is stage 1's actor Adam and lambda's Lagrange state.
class Cup final : public Algorithm {
 public:
  /// `ppo`: both stages' PPO settings (CUP.yaml: CPPOPID's with target_kl 0.01);
  /// `lagrange`: the multiplier (CUP.yaml lagrange_cfgs, upper bound 2.0).
  Cup(const PpoParams& ppo, const lagrange::LagrangeParams& lagrange);
  void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
              LogRow& row) override;
  Json state() const override;
  void load_state(const Json& j, const std::string& where) override;

 private:
  // One minibatch step of stage 2 on minibatch k of mb_: the gradient of L into grad_,
  // clipped, then the actor's Adam step; returns the minibatch's L.
  double projection_step(GaussianPolicy& pi, const RolloutBuffer& b, double lambda_k, Index k);

  PpoParams params_;
  Ppo improve_;  // stage 1: PPO on A_r (a zero multiplier)
  lagrange::Lagrange lagrange_;
  ChunkedBatch batch_;
  Minibatches mb_;
  PolicyWorkspace ws_;
  RowMat ref_mean_all_, ref_mean_;  // pi' over the batch, and over one minibatch
  Vec ref_log_std_, logp_, weights_, kl_rows_, kl_all_, grad_;
};

}  // namespace mice::deep
