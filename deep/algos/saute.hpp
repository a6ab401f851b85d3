// Saute RL's safety state (Sootla et al. 2022, "Saute RL: Almost Surely Safe Reinforcement
// Learning Using State Augmentation", eq. 5-7) and Simmer's budget controller (Sootla et
// al. 2022, "Effects of Safety State Augmentation on Safe Exploration", section 4), as
// OmniSafe runs them (PKU-Alignment/omnisafe@15603dd7 omnisafe/adapter/saute_adapter.py,
// simmer_adapter.py, common/simmer_agent.py; docs/deep.md "Saute and Simmer").
//
// The cost-shaping part of ppo-saute, trpo-saute, ppo-simmerpid and trpo-simmerpid: each
// environment carries z, the share of the safety budget left (discounted), which is
// appended to the observation the networks see; once z <= 0 the reward is replaced by a
// constant. The policy step is plain PPO or TRPO on A_r: no cost critic, no multiplier.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/params.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// Saute's settings. Defaults: PPOSaute.yaml / TRPOSaute.yaml algo_cfgs (PKU-Alignment/
/// omnisafe@15603dd7; the navigation tasks' sections override saute_gamma 0.9999 and
/// unsafe_reward -0.2, docs/deep.md).
struct SauteParams {
  double safety_budget = 25.0;  ///< safety_budget: the episode cost budget (PPOSaute.yaml:80)
  double saute_gamma = 0.999;   ///< saute_gamma: the budget's discount (PPOSaute.yaml:82)
  int max_ep_len = 1000;        ///< max_ep_len: T of the per-step budget (PPOSaute.yaml:84)
  double unsafe_reward = -1.0;  ///< unsafe_reward: the reward once z <= 0 (PPOSaute.yaml:86)
};

/// Simmer's PID budget controller. Defaults: PPOSimmerPID.yaml (PKU-Alignment/
/// omnisafe@15603dd7; upper_budget algo_cfgs, the gains control_cfgs).
struct SimmerParams {
  double upper_budget = 25.0;  ///< upper_budget: the budget's upper clamp (PPOSimmerPID.yaml:82)
  double kp = 0.0005;          ///< control_cfgs.kp (PPOSimmerPID.yaml:134)
  double ki = 0.00001;         ///< control_cfgs.ki (PPOSimmerPID.yaml:136)
  double kd = 0.0;             ///< control_cfgs.kd (PPOSimmerPID.yaml:138)
  double polyak = 0.995;       ///< control_cfgs.polyak: the error's blur (PPOSimmerPID.yaml:140)
};

/// Saute's keys (safety_budget, saute_gamma, max_ep_len, unsafe_reward) with ranges.
const params::Table<SauteParams>& saute_param_table();
/// Simmer's keys (upper_budget, simmer.kp, simmer.ki, simmer.kd, simmer.polyak).
const params::Table<SimmerParams>& simmer_param_table();

/// The factor that turns an episode budget into a per-step one: (1 - g^T) / ((1 - g) T)
/// with g = saute_gamma and T = max_ep_len (saute_adapter.py: the discounted sum of T
/// equal steps equals the budget).
double saute_scale(const SauteParams& p);

/// Simmer's controller of the (scaled) safety budget, one step per epoch from J_C
/// (simmer_agent.py SimmerPIDAgent.get_greedy_action):
///   e_k = B_k - s J_C,  ebar_k = polyak ebar_{k-1} + (1 - polyak) e_k,
///   u = kp ebar_k + ki (sum of the last 10 ebar) + kd (u_{k-1} - raw_{k-1}),
///   B_{k+1} = clamp(B_k + clamp(u, -1, 1), 1e-6, s upper_budget),
/// where s is saute_scale and u_{k-1} the step actually taken after the clamps.
class SimmerController {
 public:
  SimmerController() = default;
  /// Starts at the scaled safety budget; throws InputError naming a key out of range.
  SimmerController(const SimmerParams& params, const SauteParams& saute);

  /// One step from the epoch's J_C (episode units); returns the new scaled budget.
  double update(double ep_cost);
  /// The scaled budget B_k (per-step units, as z's decrement uses it).
  double budget() const { return budget_; }
  /// The scaled upper budget.
  double upper() const { return upper_; }

  Json to_json() const;
  void load_json(const Json& j, const std::string& where);

 private:
  SimmerParams params_;
  double scale_ = 1.0, budget_ = 0.0, upper_ = 0.0;
  double prev_error_ = 0.0, prev_action_ = 0.0, prev_raw_ = 0.0;
  std::deque<double> integral_;  // the last 10 blurred errors
};

/// The safety state of a set of environments. z starts at B / B_upper (1 for Saute) at
/// every epoch's reset and at 1 after an automatic reset within the epoch (OmniSafe's
/// SauteAdapter.step resets it to 1 for Simmer too); each step
///   z <- (z - c_t / B) / saute_gamma,  r_t <- r_t if z > 0 else unsafe_reward
/// with B the scaled budget (saute_adapter.py _safety_step, _safety_reward).
class SafetyState {
 public:
  SafetyState() = default;
  /// `num_envs` environments; with Simmer, `simmer` adapts B once per epoch.
  SafetyState(const SauteParams& params, Index num_envs, bool simmer,
              const SimmerParams& simmer_params = {});

  /// Every environment's z at an epoch's reset: B / B_upper (1 without Simmer).
  void reset();
  /// One step of every environment: updates z from `costs`, writes the shaped rewards
  /// into `out`, then sets z = 1 where `done` (the autoreset). `out` may alias `rewards`.
  void step(const Vec& rewards, const Vec& costs, const std::vector<std::uint8_t>& done, Vec& out);
  /// Simmer: the budget's step from the epoch's J_C (no-op without Simmer).
  void control(double ep_cost);

  /// z of every environment (the networks' extra input).
  const Vec& z() const { return z_; }
  /// The scaled budget B in use.
  double budget() const { return simmer_ ? controller_.budget() : budget_; }
  bool simmer() const { return simmer_; }
  /// Steps of the epoch whose reward was replaced, and steps in all.
  double unsafe_steps() const { return unsafe_steps_; }
  double steps() const { return steps_; }

  /// The controller's state (Saute alone has none: z restarts every epoch).
  Json to_json() const;
  void load_json(const Json& j, const std::string& where);

 private:
  SauteParams params_;
  bool simmer_ = false;
  SimmerController controller_;
  double budget_ = 1.0, upper_ = 1.0;
  Vec z_;
  double unsafe_steps_ = 0.0, steps_ = 0.0;
};

}  // namespace mice::deep
