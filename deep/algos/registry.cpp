#include "deep/algos/registry.hpp"

#include "lib/error.hpp"

namespace mice::deep {

namespace {

// CUP.yaml (PKU-Alignment/omnisafe@15603dd7 omnisafe/configs/on-policy/CUP.yaml) is
// PPOLag.yaml but for target_kl 0.01 (line 40) and lagrangian_upper_bound 2.0 (line 132).
void cup_defaults(PartParams& p) {
  p.ppo.target_kl = 0.01;
  p.lagrange.upper_bound = 2.0;
}

}  // namespace

const std::vector<AlgorithmInfo>& algorithms() {
  // CPO's trust region and FVP use OmniSafe's mean over action dimensions (docs/parity.md
  // 2.2 step 3); PPO's early stop sums over them (docs/parity.md 3.3). MICE-CPO and
  // MICE-PIDLag keep their base algorithm's settings (paper appendix A) and add the
  // intrinsic cost (paper section 4.2, algorithm 1). Saute and Simmer take PPO's or TRPO's
  // step on A_r alone (use_cost False: no multiplier, no cost critic).
  static const std::vector<AlgorithmInfo> list = {
      {"cpo", PolicyStep::kCpo, MultiplierKind::kNone, CostShaping::kNone,
       KlReduction::kMeanOverActions, 1e-3, "CPO.yaml model_cfgs.critic.lr (docs/parity.md 2.1)",
       "Constrained Policy Optimization (Achiam et al. 2017)"},
      {"pidlag", PolicyStep::kPpo, MultiplierKind::kPid, CostShaping::kNone,
       KlReduction::kSumOverActions, 3e-4, "CPPOPID.yaml model_cfgs.critic.lr (docs/parity.md 3.1)",
       "PPO with a PID Lagrange multiplier (Stooke et al. 2020)"},
      {"ppo-lag", PolicyStep::kPpo, MultiplierKind::kLagrange, CostShaping::kNone,
       KlReduction::kSumOverActions, 3e-4,
       "PPOLag.yaml:120 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "PPO with a Lagrange multiplier trained by Adam (Ray et al. 2019)"},
      {"trpo-lag", PolicyStep::kTrpo, MultiplierKind::kLagrange, CostShaping::kNone,
       KlReduction::kMeanOverActions, 1e-3,
       "TRPOLag.yaml:126 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "TRPO with a Lagrange multiplier trained by Adam (Ray et al. 2019)"},
      {"cup", PolicyStep::kCup, MultiplierKind::kLagrange, CostShaping::kNone,
       KlReduction::kSumOverActions, 3e-4,
       "CUP.yaml:120 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "Constrained Update Projection (Yang et al. 2022)", cup_defaults},
      {"ppo-saute", PolicyStep::kPpo, MultiplierKind::kNone, CostShaping::kSaute,
       KlReduction::kSumOverActions, 3e-4,
       "PPOSaute.yaml:128 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "PPO on the Saute-augmented task (Sootla et al. 2022)"},
      {"trpo-saute", PolicyStep::kTrpo, MultiplierKind::kNone, CostShaping::kSaute,
       KlReduction::kMeanOverActions, 1e-3,
       "TRPOSaute.yaml:134 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "TRPO on the Saute-augmented task (Sootla et al. 2022)"},
      {"ppo-simmerpid", PolicyStep::kPpo, MultiplierKind::kNone, CostShaping::kSimmer,
       KlReduction::kSumOverActions, 3e-4,
       "PPOSimmerPID.yaml:130 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "PPO-Saute with Simmer's PID-controlled budget (Sootla et al. 2022b)"},
      {"trpo-simmerpid", PolicyStep::kTrpo, MultiplierKind::kNone, CostShaping::kSimmer,
       KlReduction::kMeanOverActions, 1e-3,
       "TRPOSimmerPID.yaml:136 model_cfgs.critic.lr (PKU-Alignment/omnisafe@15603dd7)",
       "TRPO-Saute with Simmer's PID-controlled budget (Sootla et al. 2022b)"},
      {"mice-cpo", PolicyStep::kCpo, MultiplierKind::kNone, CostShaping::kMice,
       KlReduction::kMeanOverActions, 1e-3, "as cpo",
       "CPO on the extrinsic-intrinsic cost (paper appendix A.2, eq. 21-26)"},
      {"mice-pidlag", PolicyStep::kPpo, MultiplierKind::kPid, CostShaping::kMice,
       KlReduction::kSumOverActions, 3e-4, "as pidlag",
       "PID-Lagrangian PPO on the extrinsic-intrinsic cost (paper appendix A.3, eq. 27-29)"},
      {"mice-ppo-lag", PolicyStep::kPpo, MultiplierKind::kLagrange, CostShaping::kMice,
       KlReduction::kSumOverActions, 3e-4, "as ppo-lag",
       "Lagrangian PPO on the extrinsic-intrinsic cost (paper section 4.2 on ppo-lag)"},
      {"mice-trpo-lag", PolicyStep::kTrpo, MultiplierKind::kLagrange, CostShaping::kMice,
       KlReduction::kMeanOverActions, 1e-3, "as trpo-lag",
       "Lagrangian TRPO on the extrinsic-intrinsic cost (paper section 4.2 on trpo-lag)"},
      {"mice-cup", PolicyStep::kCup, MultiplierKind::kLagrange, CostShaping::kMice,
       KlReduction::kSumOverActions, 3e-4, "as cup",
       "CUP on the extrinsic-intrinsic cost (paper section 4.2 on cup)", cup_defaults},
  };
  return list;
}

const AlgorithmInfo* base_algorithm(const AlgorithmInfo& info) {
  if (!info.mice()) return nullptr;
  for (const AlgorithmInfo& a : algorithms())
    if (a.step == info.step && a.multiplier == info.multiplier && a.shaping == CostShaping::kNone)
      return &a;
  return nullptr;
}

std::string algorithm_list() {
  std::string out;
  for (const AlgorithmInfo& a : algorithms())
    out += (out.empty() ? "" : ", ") + std::string(a.name);
  return out;
}

const AlgorithmInfo& find_algorithm(const std::string& name, const std::string& where) {
  for (const AlgorithmInfo& a : algorithms())
    if (name == a.name) return a;
  throw InputError(where, "unknown algorithm '" + name + "' (known: " + algorithm_list() + ")");
}

std::unique_ptr<Algorithm> make_algorithm(const AlgorithmInfo& info, const PartParams& params) {
  if (info.step == PolicyStep::kCpo) return std::make_unique<Cpo>(params.cpo);
  if (info.step == PolicyStep::kCup) return std::make_unique<Cup>(params.ppo, params.lagrange);
  std::unique_ptr<Multiplier> multiplier = make_zero_multiplier();
  if (info.multiplier == MultiplierKind::kPid) multiplier = make_pid_multiplier(params.pid);
  if (info.multiplier == MultiplierKind::kLagrange)
    multiplier = make_lagrange_multiplier(params.lagrange);
  if (info.step == PolicyStep::kTrpo)
    return std::make_unique<Trpo>(params.trpo, std::move(multiplier));
  return std::make_unique<Ppo>(params.ppo, std::move(multiplier));
}

}  // namespace mice::deep
