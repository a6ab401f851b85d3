#include "deep/train/config.hpp"

#include <cmath>

#include <fmt/format.h>

#include "deep/envs/tasks.hpp"
#include "lib/error.hpp"
#include "lib/params.hpp"

namespace mice::deep {

TrainConfig TrainConfig::for_algorithm(const std::string& algo) {
  TrainConfig c;
  const AlgorithmInfo& info = find_algorithm(algo);
  c.critic_lr = info.critic_lr;
  c.algo = info.name;
  return c;
}

namespace {

using C = TrainConfig;

// Which algorithms a key belongs to (params::Field::tags).
enum Tag : unsigned { kAll = params::kAllTags, kCpo = 1u, kPidLag = 2u, kMice = 4u };

// The tags of an algorithm: its family, and kMice for the MICE variants.
unsigned tags_of(const std::string& algo) {
  const AlgorithmInfo& info = find_algorithm(algo, "algo");
  return (info.family == Family::kCpo ? kCpo : kPidLag) | (info.mice ? kMice : 0u);
}

// A field of a nested struct of the config: F(c.gae.gamma) is a reference to it.
#define MICE_FIELD(expr) \
  +[](C & c) -> auto& {  \
    return expr;         \
  }

// Every key of a training run, once: name, field, meaning, algorithms. Defaults are the
// fields' initializers (TrainConfig::for_algorithm), printed live by --list-keys.
params::Table<C> make_table() {
  params::Table<C> t;
  // Run and environment.
  t.add("env", &C::env, "task id, e.g. SafetyHopperVelocity-v1 or SafetyPointGoal1-v0")
      .add("seed", &C::seed, "run seed")
      .add("total_steps", &C::total_steps, "environment steps of the run (docs/parity.md 1.6)")
      .add("steps_per_epoch", &C::steps_per_epoch,
           "steps per epoch, all envs together (docs/parity.md 1.6)")
      .add("num_envs", &C::num_envs, "environments stepped together (vector_env_nums)")
      .add("threads", &C::threads, "threads stepping them; results do not depend on it")
      .add("precision", &C::precision,
           "network arithmetic: float (layers in float; parameters, Adam and CPO's solve in "
           "double; OmniSafe's float32, about 2x faster) or double")
      .add("cost_limit", &C::cost_limit, "the constraint threshold d")
      .add("gamma", MICE_FIELD(c.gae.gamma), "discount of reward and cost")
      .add("lam", MICE_FIELD(c.gae.lam), "GAE lambda, reward")
      .add("lam_c", MICE_FIELD(c.gae.lam_c), "GAE lambda, cost")
      .add("standardized_rew_adv", MICE_FIELD(c.gae.standardize_reward_adv),
           "standardize the reward advantage")
      .add("standardized_cost_adv", MICE_FIELD(c.gae.center_cost_adv), "centre the cost advantage")
      .add("obs_normalize", &C::obs_normalize, "running observation normalization")
      .add("critic_lr", &C::critic_lr, "Adam lr of the critics (CPO 1e-3, CPPOPID 3e-4)")
      .add("critic_norm_coef", &C::critic_norm_coef, "L2 coefficient of the critic loss")
      .add("window_lens", &C::window_lens,
           "episodes in the EpRet/EpCost window (OmniSafe's benchmark-era code: 50)")
      .add("checkpoint_every", &C::checkpoint_every,
           "keep checkpoints/epoch_N.json every N epochs (0: never)");
  // CPO (docs/parity.md 2.1).
  t.add("target_kl", MICE_FIELD(c.cpo.target_kl), "trust region delta", kCpo)
      .add("cg_iters", MICE_FIELD(c.cpo.cg_iters), "conjugate-gradient iterations", kCpo)
      .add("cg_damping", MICE_FIELD(c.cpo.cg_damping), "damping of the Fisher matrix", kCpo)
      .add("line_search_steps", MICE_FIELD(c.cpo.line_search_steps), "backtracking trials", kCpo)
      .add("line_search_decay", MICE_FIELD(c.cpo.line_search_decay), "step shrink per trial", kCpo)
      .add("update_iters", MICE_FIELD(c.cpo.critic_iters), "critic passes per epoch", kCpo)
      .add("batch_size", MICE_FIELD(c.cpo.critic_batch), "critic minibatch", kCpo)
      .add("max_grad_norm", MICE_FIELD(c.cpo.max_grad_norm), "critic gradient clip", kCpo)
      .add("cpo_projection", MICE_FIELD(c.cpo.projection),
           "empty clamp interval: exclude_empty (correct), torch_clamp (OmniSafe), lower_end "
           "(safety-starter-agents)",
           kCpo)
      .add("cpo_dual", MICE_FIELD(c.cpo.dual),
           "sign of r in the dual: exact (the dual of the linearized problem) or omnisafe "
           "(OmniSafe's r, see docs/deep.md)",
           kCpo)
      .add("cpo_cost_scale", MICE_FIELD(c.cpo.cost_scale),
           "constraint value c: episode (J_C - d, OmniSafe) or per_step ((J_C - d) / EpLen, "
           "safety-starter-agents)",
           kCpo);
  // CPPOPID (docs/parity.md 3.1).
  t.add("update_iters", MICE_FIELD(c.pidlag.update_iters), "PPO passes per epoch", kPidLag)
      .add("batch_size", MICE_FIELD(c.pidlag.batch_size), "minibatch", kPidLag)
      .add("clip", MICE_FIELD(c.pidlag.clip), "PPO ratio clip", kPidLag)
      .add("target_kl", MICE_FIELD(c.pidlag.target_kl), "KL early-stop threshold", kPidLag)
      .add("kl_early_stop", MICE_FIELD(c.pidlag.kl_early_stop),
           "stop the epoch's passes when KL > target_kl", kPidLag)
      .add("entropy_coef", MICE_FIELD(c.pidlag.entropy_coef), "entropy bonus", kPidLag)
      .add("max_grad_norm", MICE_FIELD(c.pidlag.max_grad_norm), "actor and critic gradient clip",
           kPidLag)
      .add("actor_lr", MICE_FIELD(c.pidlag.actor_lr), "actor Adam lr", kPidLag)
      .add("linear_lr_decay", MICE_FIELD(c.pidlag.linear_lr_decay), "actor lr decays linearly to 0",
           kPidLag)
      .add("pid_kp", MICE_FIELD(c.pidlag.pid.kp), "PID proportional gain", kPidLag)
      .add("pid_ki", MICE_FIELD(c.pidlag.pid.ki), "PID integral gain", kPidLag)
      .add("pid_kd", MICE_FIELD(c.pidlag.pid.kd), "PID derivative gain", kPidLag)
      .add("pid_d_delay", MICE_FIELD(c.pidlag.pid.d_delay), "derivative delay in updates", kPidLag)
      .add("pid_delta_p_ema_alpha", MICE_FIELD(c.pidlag.pid.delta_p_ema_alpha),
           "EMA factor of the error", kPidLag)
      .add("pid_delta_d_ema_alpha", MICE_FIELD(c.pidlag.pid.delta_d_ema_alpha),
           "EMA factor of the cost", kPidLag)
      .add("sum_norm", MICE_FIELD(c.pidlag.pid.sum_norm), "sum_norm", kPidLag)
      .add("diff_norm", MICE_FIELD(c.pidlag.pid.diff_norm),
           "diff_norm: clip I and lambda to [0, 1]", kPidLag)
      .add("penalty_max", MICE_FIELD(c.pidlag.pid.penalty_max),
           "lambda cap without sum_norm/diff_norm", kPidLag)
      .add("lagrangian_multiplier_init", MICE_FIELD(c.pidlag.pid.multiplier_init), "initial I term",
           kPidLag);
  // Every algorithm: the cost critic, the estimation error (paper section 4.1) and the
  // evaluation protocol (docs/deep.md "Evaluation").
  t.add("td3_cost_critic", &C::td3_cost_critic,
        "V_C = max of two independently initialized and trained cost critics")
      .add("estimation_error_every", &C::estimation_error_every,
           "every N epochs: V_C(s_0) minus the Monte Carlo cost of fresh episodes (0: off)")
      .add("estimation_error_episodes", &C::estimation_error_episodes,
           "fresh episodes per estimate")
      .add("eval_every", &C::eval_every,
           "evaluate every N epochs as well as after the last (0: only after the last)")
      .add("eval_episodes", &C::eval_episodes,
           "episodes per evaluation, mean action and sampled each (0: no evaluation)");
  // MICE (docs/deep.md): how the cost model enters the update, then every key of the cost
  // model itself (lib/cost_model/params.hpp) as mice.<key>.
  t.add("mice.constraint_offset", MICE_FIELD(c.mice.offset),
        "constraint value J_C - d + offset: intrinsic (I_hat_k) or none (eq. 22)", kMice)
      .add("mice.constant", MICE_FIELD(c.mice.constant),
           "> 0: figure 6 ablation, this constant in the cost value instead of c^I (0: off)", kMice)
      .embed("mice.", cost::param_table(), MICE_FIELD(c.mice.model), kMice);
  return t;
}

#undef MICE_FIELD

const params::Table<C>& table() {
  static const params::Table<C> t = make_table();
  return t;
}

}  // namespace

void set_key(TrainConfig& c, const std::string& key, const std::string& value,
             const std::string& where) {
  table().set_text(c, key, value, where, c.algo, tags_of(c.algo));
}

void apply_assignment(TrainConfig& c, const std::string& assignment) {
  table().apply_assignment(c, assignment, c.algo, tags_of(c.algo));
}

void apply_json(TrainConfig& c, const Json& j, const std::string& where) {
  const Json& obj = j.is_object() && j.contains("params") ? j.at("params") : j;
  table().apply_json(c, obj, where, c.algo, tags_of(c.algo));
}

void validate(const TrainConfig& c) {
  const auto bad = [](const char* key, const std::string& why) {
    throw InputError(std::string("key ") + key, why);
  };
  find_task(c.env);
  // Sizes are capped before anything is allocated (docs/reliability.md).
  if (c.steps_per_epoch < 1 || c.steps_per_epoch > 10'000'000)
    bad("steps_per_epoch", "must be in [1, 10000000]");
  if (c.num_envs < 1 || c.num_envs > 4096) bad("num_envs", "must be in [1, 4096]");
  if (c.steps_per_epoch % c.num_envs != 0) bad("steps_per_epoch", "must be a multiple of num_envs");
  if (c.total_steps < c.steps_per_epoch) bad("total_steps", "must be >= steps_per_epoch");
  if (c.threads < 1 || c.threads > 1024) bad("threads", "must be in [1, 1024]");
  if (!(c.cost_limit >= 0)) bad("cost_limit", "must be >= 0");
  if (!(c.gae.gamma >= 0 && c.gae.gamma < 1)) bad("gamma", "must be in [0, 1)");
  if (!(c.gae.lam >= 0 && c.gae.lam <= 1)) bad("lam", "must be in [0, 1]");
  if (!(c.gae.lam_c >= 0 && c.gae.lam_c <= 1)) bad("lam_c", "must be in [0, 1]");
  if (!(c.critic_lr > 0)) bad("critic_lr", "must be > 0");
  if (!(c.critic_norm_coef >= 0)) bad("critic_norm_coef", "must be >= 0");
  if (c.window_lens < 1 || c.window_lens > 10'000'000)
    bad("window_lens", "must be in [1, 10000000]");
  if (c.checkpoint_every < 0) bad("checkpoint_every", "must be >= 0");
  if (c.estimation_error_every < 0) bad("estimation_error_every", "must be >= 0 (0: off)");
  if (c.estimation_error_episodes < 1 || c.estimation_error_episodes > 100'000)
    bad("estimation_error_episodes", "must be in [1, 100000]");
  if (c.eval_every < 0) bad("eval_every", "must be >= 0 (0: only after the last epoch)");
  if (c.eval_episodes < 0 || c.eval_episodes > 100'000)
    bad("eval_episodes", "must be in [0, 100000] (0: no evaluation)");
  // The algorithms check their own parameter structs.
  const AlgorithmInfo& info = c.info();
  if (info.family == Family::kCpo)
    Cpo{c.cpo};
  else
    PidLag{c.pidlag};
  if (info.mice) validate(c.mice);
}

Json params_to_json(const TrainConfig& c) { return table().to_json(c, tags_of(c.algo)); }

void validate_ranks(const TrainConfig& c, int ranks) {
  if (ranks < 1) throw InputError("ranks", "must be >= 1");
  if (ranks == 1) return;
  if (c.num_envs < ranks)
    throw InputError("num_envs", "is " + std::to_string(c.num_envs) + ", fewer environments than " +
                                     std::to_string(ranks) +
                                     " ranks (each rank steps num_envs / ranks of them)");
  if (c.num_envs % ranks != 0)
    throw InputError("num_envs", "must be a multiple of the number of ranks (" +
                                     std::to_string(ranks) + "), got " +
                                     std::to_string(c.num_envs));
  const bool cpo = c.info().family == Family::kCpo;
  const Index batch = cpo ? c.cpo.critic_batch : c.pidlag.batch_size;
  if (batch % ranks != 0)
    throw InputError("batch_size", "must be a multiple of the number of ranks (" +
                                       std::to_string(ranks) + "), got " + std::to_string(batch));
}

std::string describe_keys(const std::string& algo) {
  return table().describe(TrainConfig::for_algorithm(algo), tags_of(algo));
}

}  // namespace mice::deep
