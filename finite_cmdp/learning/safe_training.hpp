// The tabular safe policy optimization runs of the teaching demo: CPO, MICE-CPO, PIDLag
// and MICE-PIDLag on a finite CMDP. Each iteration samples episodes from the current
// policy, estimates advantages and J_C from them (episodes.hpp), updates the policy, and
// records the exact J_R and J_C of the policy it ran (evaluate, for reporting only).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "finite_cmdp/learning/cpo.hpp"
#include "finite_cmdp/learning/episodes.hpp"
#include "finite_cmdp/learning/pidlag.hpp"
#include "lib/cost_model/params.hpp"
#include "lib/params.hpp"

namespace mice::cmdp {

/// The four algorithms.
enum class SafeAlgorithm { Cpo, MiceCpo, PidLag, MicePidLag };
/// Names of SafeAlgorithm's values (lib/params.hpp).
constexpr std::array<EnumName<SafeAlgorithm>, 4> enum_names(SafeAlgorithm) {
  return {{
      {SafeAlgorithm::Cpo, "cpo"},
      {SafeAlgorithm::MiceCpo, "mice-cpo"},
      {SafeAlgorithm::PidLag, "pidlag"},
      {SafeAlgorithm::MicePidLag, "mice-pidlag"},
  }};
}

/// All four, in the order above.
std::vector<SafeAlgorithm> all_safe_algorithms();
/// True for the MICE variants (they use the extrinsic-intrinsic cost).
bool uses_intrinsic(SafeAlgorithm a);

/// One run's settings. The policy is a direct tabular policy starting uniform; PIDLag's
/// step keeps it a softmax policy (every probability stays > 0).
struct SafeTrainingParams {
  /// Which algorithm. Default CPO.
  SafeAlgorithm algorithm = SafeAlgorithm::Cpo;
  /// Policy updates. Default 100 (the teaching demo: about a second per run on the 7x5 grid).
  Index iterations = 100;
  /// Seed of the episode sampler. Default 0.
  std::uint64_t seed = 0;
  /// Cost threshold d; NaN (the default) takes the model's threshold.
  double threshold = std::numeric_limits<double>::quiet_NaN();
  /// Episodes per iteration. Defaults: SamplingParams.
  SamplingParams sampling;
  /// CPO step (CPO, MICE-CPO). Defaults: OmniSafe CPO.
  TabularCpoParams cpo;
  /// PID multiplier and policy step (PIDLag, MICE-PIDLag). Defaults: OmniSafe CPPOPID.
  TabularPidLagParams pidlag;
  /// The MICE cost model (MICE variants; paper variant, eq. 3 exact). Defaults:
  /// docs/cost_model.md 2.
  cost::CostModelParams cost;
  /// Keep pi_k and the c^I table of every step in the trace (`mice cmdp train
  /// --check-bounds`). Default false.
  bool record_steps = false;
};

/// The keys of `mice cmdp train` with their ranges: iterations, seed, episodes and
/// max_length (sampling_table), target_kl, solver and floor (cpo_table), and pid_kl, kp,
/// ki, kd (pidlag_table's target_kl, pid_kp, pid_ki, pid_kd). The threshold (NaN: the
/// model's), the algorithm and the cost model are set apart.
const params::Table<SafeTrainingParams>& safe_training_table();

/// Checks the settings; throws InputError naming the field.
void validate(const SafeTrainingParams& p);

/// Per-iteration records of one run; index k is the policy pi_k that sampled iteration k
/// (k = 0 the uniform start), `final_*` the policy after the last update.
struct SafeTrainingTrace {
  SafeAlgorithm algorithm = SafeAlgorithm::Cpo;
  double threshold = 0.0;              ///< d used
  std::vector<double> J_R, J_C;        ///< exact J_R(pi_k), J_C(pi_k) (extrinsic)
  std::vector<double> J_C_estimated;   ///< J_C estimated from the episodes of iteration k
  std::vector<double> J_EI_estimated;  ///< J_C + J_I estimated (equals J_C_estimated w/o MICE)
  std::vector<int> violation;          ///< 1 when the exact J_C(pi_k) > d
  std::vector<Index> violations;       ///< cumulative number of violations up to k
  std::vector<double> lambda;          ///< PID multiplier used for the step (0 for CPO)
  std::vector<std::string> cpo_case;   ///< CPO case of the step (empty for PIDLag)
  /// CPO steps whose solver answer was uncertified (gap > kCertifiedStepGap) and replaced
  /// by the best of both solvers and pi_k (finite_cmdp/learning/cpo.hpp)
  Index cpo_fallbacks = 0;
  std::vector<double> kl;          ///< average KL(pi_{k+1} || pi_k) under the occupancy
  std::vector<Index> memory_size;  ///< flashbulb-memory entries (0 without MICE)
  /// With record_steps: pi_0, ..., pi_N, and per step k the c^I table the update used
  /// (the sampled mean c^I per (s, a); zeros without MICE) and its trust-region size.
  std::vector<Policy> policies;
  std::vector<RowMat> step_intrinsic;
  double step_delta = 0.0;
  Policy final_policy;                      ///< pi_N
  double final_J_R = 0.0, final_J_C = 0.0;  ///< exact values of pi_N
};

/// Runs one algorithm from the uniform policy. The same settings give the same trace.
SafeTrainingTrace train_safe(const Cmdp& m, const SafeTrainingParams& p);

}  // namespace mice::cmdp
