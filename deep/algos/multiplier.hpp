// The multiplier part of a Lagrangian algorithm: lambda of the mixed advantage
// (A_r - lambda A_c) / (1 + lambda), updated once per epoch from J_C before the policy
// step. Two controllers, as OmniSafe has them: PID (CPPOPID, lib/lagrange/pid_lagrange.hpp)
// and Lagrange with Adam (PPO-Lag, TRPO-Lag, lib/lagrange/lagrange.hpp).
#pragma once

#include <memory>
#include <string>

#include "deep/algos/common.hpp"
#include "lib/lagrange/lagrange.hpp"
#include "lib/lagrange/pid_lagrange.hpp"

namespace mice::deep {

/// One controller of lambda.
class Multiplier {
 public:
  virtual ~Multiplier() = default;
  /// One update from the epoch's J_C and the limit d.
  virtual void update(double ep_cost, double cost_limit) = 0;
  /// lambda for this epoch's policy step.
  virtual double lambda() const = 0;
  /// Its progress.csv columns, Train/Lagrange first.
  virtual void log(LogRow& row) const = 0;
  /// The key of its state in the algorithm's checkpoint ("pid", "lagrange").
  virtual const char* name() const = 0;
  virtual Json state() const = 0;
  virtual void load_state(const Json& j, const std::string& where) = 0;
};

/// lambda = 0 always, no columns, no state: PPO on A_r alone (CUP's first stage).
std::unique_ptr<Multiplier> make_zero_multiplier();
/// The PID controller of Stooke et al. (2020) as OmniSafe's CPPOPID runs it.
std::unique_ptr<Multiplier> make_pid_multiplier(const lagrange::PidLagrangeParams& params);
/// OmniSafe's Lagrange: lambda trained by Adam on -lambda (J_C - d), clamped.
std::unique_ptr<Multiplier> make_lagrange_multiplier(const lagrange::LagrangeParams& params);

}  // namespace mice::deep
