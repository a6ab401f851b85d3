#include "finite_cmdp/learning/safe_training.hpp"

#include <cmath>
#include <memory>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/learning/episode_intrinsic.hpp"
#include "lib/error.hpp"

namespace mice::cmdp {

std::vector<SafeAlgorithm> all_safe_algorithms() {
  return {SafeAlgorithm::Cpo, SafeAlgorithm::MiceCpo, SafeAlgorithm::PidLag,
          SafeAlgorithm::MicePidLag};
}

bool uses_intrinsic(SafeAlgorithm a) {
  return a == SafeAlgorithm::MiceCpo || a == SafeAlgorithm::MicePidLag;
}

const params::Table<SafeTrainingParams>& safe_training_table() {
  using P = SafeTrainingParams;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("iterations", &P::iterations, "policy updates")
        .in(params::Range::closed(1, 1e8))
        .add("seed", &P::seed, "seed of the episodes")
        .embed(sampling_table(), [](P& p) -> SamplingParams& { return p.sampling; },
               {{"episodes", "episodes"}, {"max_length", "max_length"}})
        .embed(cpo_table(), [](P& p) -> TabularCpoParams& { return p.cpo; },
               {{"target_kl", "target_kl"}, {"solver", "solver"}, {"floor", "floor"}})
        .embed(pidlag_table(), [](P& p) -> TabularPidLagParams& { return p.pidlag; },
               {{"target_kl", "pid_kl"}, {"pid_kp", "kp"}, {"pid_ki", "ki"}, {"pid_kd", "kd"}});
    return t;
  }();
  return table;
}

void validate(const SafeTrainingParams& p) {
  safe_training_table().check(p, params::flag_name);
  if (!std::isnan(p.threshold) && !(std::isfinite(p.threshold) && p.threshold >= 0.0))
    throw InputError("threshold", "must be finite and >= 0");
  validate(p.sampling);
  validate(p.cpo);
  validate(p.pidlag);
  if (uses_intrinsic(p.algorithm)) cost::validate(p.cost);
}

SafeTrainingTrace train_safe(const Cmdp& m, const SafeTrainingParams& p) {
  validate(p);
  const bool cpo = p.algorithm == SafeAlgorithm::Cpo || p.algorithm == SafeAlgorithm::MiceCpo;
  const double d = std::isnan(p.threshold) ? m.threshold : p.threshold;
  if (!(std::isfinite(d) && d >= 0.0))
    throw InputError("threshold", "the model's threshold must be finite and >= 0");

  // Run data: policy, sampler, estimates, the MICE cost model, the PID controller.
  Policy pi = uniform_policy(m);
  EpisodeSampler sampler(m, p.seed);
  EpisodeBatch batch;
  Estimate est;
  std::vector<double> intrinsic;
  std::unique_ptr<EpisodeIntrinsic> mice;
  if (uses_intrinsic(p.algorithm)) mice = std::make_unique<EpisodeIntrinsic>(m, p.cost);
  lagrange::PidLagrange pid(p.pidlag.pid);

  SafeTrainingTrace tr;
  tr.algorithm = p.algorithm;
  tr.threshold = d;
  Index violations = 0;
  for (Index k = 0; k < p.iterations; ++k) {
    // Exact values of the policy that acts in this iteration (reporting only).
    const Evaluation exact = evaluate(m, pi);
    const int violated = exact.J_C > d ? 1 : 0;
    violations += violated;
    tr.J_R.push_back(exact.J_R);
    tr.J_C.push_back(exact.J_C);
    tr.violation.push_back(violated);
    tr.violations.push_back(violations);

    // Samples, c^I (MICE: memory first, then eq. 3 with k = this iteration), estimates.
    sampler.sample(pi, p.sampling, batch);
    if (mice) mice->process(batch, d, double(k), intrinsic);
    estimate(m, pi, batch, mice ? &intrinsic : nullptr, est);
    const RowMat cost_adv = mice ? RowMat(est.A_C + est.intrinsic) : est.A_C;
    tr.J_C_estimated.push_back(est.J_C);
    tr.J_EI_estimated.push_back(est.J_C + est.J_I);
    tr.memory_size.push_back(mice ? mice->memory().size() : 0);

    // The policy update (recorded with its c^I table when asked).
    if (p.record_steps) {
      tr.policies.push_back(pi);
      tr.step_intrinsic.push_back(mice ? est.intrinsic : RowMat::Zero(m.num_states, m.num_actions));
    }
    if (cpo) {
      const CpoInputs in{est.occupancy, est.A_R, cost_adv, est.J_C, m.gamma, d};
      CpoStep step = cpo_step(pi, in, p.cpo);
      tr.lambda.push_back(0.0);
      tr.cpo_case.push_back(name_of(step.kind));
      if (step.fallback) ++tr.cpo_fallbacks;
      tr.kl.push_back(step.kl);
      pi = std::move(step.pi);
    } else {
      pid.update(est.J_C + est.J_I, d);
      const double lambda = pid.lambda();
      const RowMat adv = (est.A_R - lambda * cost_adv) / (1.0 + lambda);
      double kl = 0.0;
      pi = softmax_npg_step(pi, est.occupancy, adv, p.pidlag, &kl);
      tr.lambda.push_back(lambda);
      tr.kl.push_back(kl);
    }
  }
  const Evaluation last = evaluate(m, pi);
  if (p.record_steps) {
    tr.policies.push_back(pi);
    tr.step_delta = cpo ? p.cpo.target_kl : p.pidlag.target_kl;
  }
  tr.final_policy = pi;
  tr.final_J_R = last.J_R;
  tr.final_J_C = last.J_C;
  return tr;
}

}  // namespace mice::cmdp
