// Constrained Policy Optimization (Achiam et al. 2017) as OmniSafe implements it
// (docs/parity.md 2): conjugate gradient on exact Fisher-vector products,
// the dual solve of the linearized problem with all five cases, a backtracking line
// search with reward, cost and KL acceptance tests, then the critics.
#pragma once

#include <array>
#include <string>

#include "deep/algos/common.hpp"
#include "deep/algos/natural_gradient.hpp"
#include "lib/params.hpp"

namespace mice::deep {

/// How an empty clamp interval (lower > upper) is projected in the dual solve.
enum class CpoProjection {
  /// The candidate whose interval is empty is not a solution of its sub-problem and is
  /// dropped; the other candidate is taken (the default: the correct dual).
  kExcludeEmpty,
  /// torch.clamp: returns the upper end (OmniSafe and SafePO, docs/parity.md 2.4).
  kTorchClamp,
  /// max(lower, min(upper, x)): returns the lower end (safety-starter-agents,
  /// docs/parity.md 2.3).
  kLowerEnd,
};
/// Names of CpoProjection's values (lib/params.hpp).
constexpr std::array<EnumName<CpoProjection>, 3> enum_names(CpoProjection) {
  return {{
      {CpoProjection::kExcludeEmpty, "exclude_empty"},
      {CpoProjection::kTorchClamp, "torch_clamp"},
      {CpoProjection::kLowerEnd, "lower_end"},
  }};
}

/// Which sign of r = g^T H^-1 b enters the dual formulas.
enum class CpoDualForm {
  /// The dual of the linearized problem itself: the printed formulas (CPO paper,
  /// safety-starter-agents) take g as the gradient of the loss, so with g the gradient
  /// of the reward surrogate they need -r. Checked against brute force (tests/train).
  /// The default.
  kExact,
  /// OmniSafe's cpo.py: g is the gradient of the reward surrogate and r = g^T H^-1 b
  /// enters the formulas unchanged, which makes the step of cases 1 and 2 leave the
  /// linearized constraint or the trust region (docs/deep.md, finding).
  kOmniSafe,
};
/// Names of CpoDualForm's values (lib/params.hpp).
constexpr std::array<EnumName<CpoDualForm>, 2> enum_names(CpoDualForm) {
  return {{
      {CpoDualForm::kExact, "exact"},
      {CpoDualForm::kOmniSafe, "omnisafe"},
  }};
}

/// How the constraint value c of the linearized problem is scaled.
enum class CpoCostScale {
  /// c = J_C - d with J_C the mean undiscounted episode cost (OmniSafe; the paper's and
  /// the benchmark tables' setting; docs/parity.md 2.2 step 6). The default.
  kEpisode,
  /// c = (J_C - d) / mean episode length (safety-starter-agents, docs/parity.md 2.3 item 1).
  kPerStep,
};
/// Names of CpoCostScale's values (lib/params.hpp).
constexpr std::array<EnumName<CpoCostScale>, 2> enum_names(CpoCostScale) {
  return {{
      {CpoCostScale::kEpisode, "episode"},
      {CpoCostScale::kPerStep, "per_step"},
  }};
}

/// CPO's settings. Defaults: OmniSafe's CPO.yaml (docs/parity.md 2.1) unless stated.
struct CpoParams {
  double target_kl = 0.01;         ///< delta, trust-region size (CPO.yaml target_kl; table 1)
  int cg_iters = 15;               ///< conjugate-gradient iterations (CPO.yaml cg_iters)
  double cg_damping = 0.1;         ///< H + damping I (CPO.yaml cg_damping)
  int line_search_steps = 20;      ///< backtracking trials (OmniSafe cpo.py total_steps=20)
  double line_search_decay = 0.8;  ///< step fraction factor per trial (OmniSafe decay 0.8)
  int critic_iters = 10;           ///< critic passes per epoch (CPO.yaml update_iters)
  Index critic_batch = 128;        ///< critic minibatch (CPO.yaml batch_size)
  double max_grad_norm = 40.0;     ///< critic gradient clip (CPO.yaml max_grad_norm)
  CpoDualForm dual = CpoDualForm::kExact;                   ///< the sign of r (finding)
  CpoProjection projection = CpoProjection::kExcludeEmpty;  ///< docs/parity.md 2.4: defect fixed
  CpoCostScale cost_scale = CpoCostScale::kEpisode;         ///< OmniSafe, docs/parity.md 2.2 step 6
};

/// The dual solution of the linearized CPO problem
///   max_d g^T d  s.t.  c + b^T d <= 0,  d^T H d / 2 <= delta,
/// expressed as the step d = coef_x * x + coef_p * p with x = H^-1 g, p = H^-1 b.
struct CpoDual {
  int optim_case = 0;       ///< OmniSafe's case: 4/3 TRPO step, 2/1 boundary, 0 recovery
  double lambda = 0.0;      ///< lambda*
  double nu = 0.0;          ///< nu*
  double coef_x = 0.0;      ///< weight of x in the step
  double coef_p = 0.0;      ///< weight of p in the step
  double A = 0.0, B = 0.0;  ///< q - r^2/s and 2 delta - c^2/s (0 in case 4)
};

/// Solves the dual from q = x^T H x, r = g^T p, s = b^T p, the constraint value c, the
/// trust region delta and b^T b (docs/parity.md 2.2 steps 7-8, with OmniSafe's 1e-8
/// guards), where g is the gradient of the reward surrogate and b that of the cost
/// surrogate.
CpoDual cpo_dual(double q, double r, double s, double c, double delta, double b_dot_b,
                 CpoDualForm form, CpoProjection projection);

/// The algorithm. Buffers for the batch are allocated on the first update and reused.
class Cpo final : public Algorithm {
 public:
  explicit Cpo(const CpoParams& params = {});
  void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
              LogRow& row) override;
  Json state() const override { return Json::object(); }
  void load_state(const Json&, const std::string&) override {}
  const CpoParams& params() const { return params_; }

 private:
  CpoParams params_;
  NaturalGradient ng_;  // the batch passes, conjugate gradients and critics
  Vec g_, bgrad_, x_, p_, step_, theta0_, hv_;
};

}  // namespace mice::deep
