// The one list of the on-policy algorithms `mice train` runs, and what each one decides:
// its update, its parameter keys, its KL reduction, its critic settings and whether the
// MICE cost model shapes its cost signal.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "deep/algos/common.hpp"
#include "deep/algos/cpo.hpp"
#include "deep/algos/cup.hpp"
#include "deep/algos/ppo.hpp"
#include "deep/algos/saute.hpp"
#include "deep/algos/trpo.hpp"
#include "deep/nets/gaussian_policy.hpp"
#include "lib/lagrange/lagrange.hpp"
#include "lib/lagrange/pid_lagrange.hpp"

namespace mice::deep {

/// The policy step an algorithm takes (and so which settings and keys it reads).
enum class PolicyStep {
  kCpo,   ///< CPO's trust-region step (deep/algos/cpo.hpp)
  kPpo,   ///< PPO-clip on the mixed advantage (deep/algos/ppo.hpp)
  kTrpo,  ///< TRPO's natural-gradient step on the mixed advantage (deep/algos/trpo.hpp)
  kCup,   ///< CUP's PPO step on A_r, then its projection (deep/algos/cup.hpp)
};

/// How lambda of the mixed advantage is set (deep/algos/multiplier.hpp).
enum class MultiplierKind {
  kNone,      ///< no multiplier (CPO solves its own dual)
  kPid,       ///< the PID controller (CPPOPID)
  kLagrange,  ///< lambda trained by Adam (PPOLag)
};

/// What shapes the cost or reward signal before the update.
enum class CostShaping {
  kNone,    ///< the task's reward and cost as they are
  kMice,    ///< the MICE cost model adds c^I (deep/algos/mice.hpp)
  kSaute,   ///< Saute's safety state z: observation augmented, reward replaced at z <= 0
  kSimmer,  ///< Saute with Simmer's PID controller of the budget (deep/algos/saute.hpp)
};

/// The settings of every part an algorithm may be built from; each algorithm reads those
/// of its parts (TrainConfig holds them).
struct PartParams {
  CpoParams cpo = {};                      ///< CPO's step (docs/parity.md 2.1)
  PpoParams ppo = {};                      ///< PPO's step (docs/parity.md 3.1)
  TrpoParams trpo = {};                    ///< TRPO's step (TRPOLag.yaml, deep/algos/trpo.hpp)
  lagrange::PidLagrangeParams pid = {};    ///< the PID multiplier (CPPOPID.yaml lagrange_cfgs)
  lagrange::LagrangeParams lagrange = {};  ///< the Adam multiplier (PPOLag.yaml lagrange_cfgs)
  SauteParams saute = {};                  ///< Saute's safety state (PPOSaute.yaml algo_cfgs)
  SimmerParams simmer = {};                ///< Simmer's controller (PPOSimmerPID.yaml)
};

/// One registered algorithm: a policy step, a multiplier and its cost shaping. Adding one
/// built from existing parts is one line in registry.cpp.
struct AlgorithmInfo {
  const char* name;           ///< --algo value
  PolicyStep step;            ///< its policy step and keys
  MultiplierKind multiplier;  ///< its multiplier and keys
  CostShaping shaping;        ///< what shapes its signal (MICE, Saute, Simmer or nothing)
  KlReduction kl;             ///< KL of its trust region / early stop
  double critic_lr;           ///< default Adam lr of both critics
  const char* critic_note;    ///< where that default comes from
  const char* summary;        ///< one line for --help
  /// Its defaults where they differ from its parts' (CUP.yaml's target_kl and lambda's
  /// upper bound); null: the parts' own.
  void (*defaults)(PartParams&) = nullptr;

  /// The MICE cost model runs (deep/algos/mice.hpp).
  bool mice() const { return shaping == CostShaping::kMice; }
  /// Saute's safety state runs (Saute or Simmer).
  bool saute() const { return shaping == CostShaping::kSaute || shaping == CostShaping::kSimmer; }
  /// A cost critic is trained and read (OmniSafe's use_cost; false for Saute and Simmer,
  /// whose update sees the reward alone).
  bool cost_critic() const { return !saute(); }
};

/// Every algorithm, in the order --help lists them.
const std::vector<AlgorithmInfo>& algorithms();

/// The algorithm called `name`; throws InputError naming `where` and the known names.
const AlgorithmInfo& find_algorithm(const std::string& name, const std::string& where = "--algo");

/// The algorithm a MICE algorithm builds on (same parts, no cost model): cpo for
/// mice-cpo; nullptr for an algorithm that is not a MICE one.
const AlgorithmInfo* base_algorithm(const AlgorithmInfo& info);

/// "cpo, pidlag, ...": every name, in order.
std::string algorithm_list();

/// The update of `info` built from its parts' settings; throws InputError naming a setting
/// out of range.
std::unique_ptr<Algorithm> make_algorithm(const AlgorithmInfo& info, const PartParams& params);

}  // namespace mice::deep
