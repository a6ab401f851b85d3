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
  if (info.defaults != nullptr) info.defaults(c);
  c.algo = info.name;
  return c;
}

namespace {

using C = TrainConfig;

// Which algorithms a key belongs to (params::Field::tags): the parts that read it.
enum Tag : unsigned {
  kAll = params::kAllTags,
  kCpo = 1u,          // CPO's policy step
  kPpo = 2u,          // PPO's policy step
  kMice = 4u,         // the MICE cost model
  kPid = 8u,          // the PID multiplier
  kLagrange = 16u,    // the Adam multiplier
  kTrpo = 32u,        // TRPO's policy step
  kSaute = 64u,       // Saute's safety state (Saute and Simmer)
  kSimmer = 128u,     // Simmer's budget controller
  kCostCritic = 256u  // a trained cost critic (every algorithm but Saute and Simmer)
};

// The tags of an algorithm: its policy step, its multiplier, its cost shaping, and
// kCostCritic where it trains one.
unsigned tags_of(const std::string& algo) {
  const AlgorithmInfo& info = find_algorithm(algo, "algo");
  const unsigned multiplier = info.multiplier == MultiplierKind::kPid        ? kPid
                              : info.multiplier == MultiplierKind::kLagrange ? kLagrange
                                                                             : 0u;
  // CUP's two stages read PPO's keys.
  const unsigned step = info.step == PolicyStep::kCpo    ? kCpo
                        : info.step == PolicyStep::kTrpo ? kTrpo
                                                         : kPpo;
  const unsigned shaping = info.shaping == CostShaping::kMice     ? kMice
                           : info.shaping == CostShaping::kSaute  ? kSaute
                           : info.shaping == CostShaping::kSimmer ? kSaute | kSimmer
                                                                  : 0u;
  return step | multiplier | shaping | (info.cost_critic() ? kCostCritic : 0u);
}

// A field of a nested struct of the config: F(c.gae.gamma) is a reference to it.
#define MICE_FIELD(expr) \
  +[](C & c) -> auto& {  \
    return expr;         \
  }

// Every key of a training run, once: name, field, meaning, algorithms. Defaults are the
// fields' initializers (TrainConfig::for_algorithm), printed live by --list-keys.
params::Table<C> make_table() {
  using params::Range;
  params::Table<C> t;
  // Run and environment.
  t.add("env", &C::env, "task id, e.g. SafetyHopperVelocity-v1 or SafetyPointGoal1-v0")
      .add("seed", &C::seed, "run seed")
      .add("total_steps", &C::total_steps, "environment steps of the run (docs/parity.md 1.6)")
      .add("steps_per_epoch", &C::steps_per_epoch,
           "steps per epoch, all envs together (docs/parity.md 1.6)")
      .in(Range::closed(1, 1e7))
      .add("num_envs", &C::num_envs, "environments stepped together (vector_env_nums)")
      .in(Range::closed(1, 4096))
      .add("threads", &C::threads, "threads stepping them; results do not depend on it")
      .in(Range::closed(1, 1024))
      .add("precision", &C::precision,
           "network arithmetic: float (layers in float; parameters, Adam and CPO's solve in "
           "double; OmniSafe's float32, about 2x faster) or double")
      .add("cost_limit", &C::cost_limit, "the constraint threshold d")
      .in(Range::at_least(0))
      .add("gamma", MICE_FIELD(c.gae.gamma), "discount of reward and cost")
      .in(Range::closed_open(0, 1))
      .add("lam", MICE_FIELD(c.gae.lam), "GAE lambda, reward")
      .in(Range::closed(0, 1))
      .add("lam_c", MICE_FIELD(c.gae.lam_c), "GAE lambda, cost")
      .in(Range::closed(0, 1))
      .add("standardized_rew_adv", MICE_FIELD(c.gae.standardize_reward_adv),
           "standardize the reward advantage")
      .add("standardized_cost_adv", MICE_FIELD(c.gae.center_cost_adv), "centre the cost advantage")
      .add("obs_normalize", &C::obs_normalize, "running observation normalization")
      .add("reward_normalize", &C::reward_normalize,
           "running standardization of each step's reward (OmniSafe's RewardNormalize)")
      .add("cost_normalize", &C::cost_normalize,
           "running standardization of each step's cost (OmniSafe's CostNormalize); "
           "EpCost and J_C stay raw")
      .add("critic_lr", &C::critic_lr, "Adam lr of the critics (CPO 1e-3, CPPOPID 3e-4)")
      .in(Range::above(0))
      .add("critic_norm_coef", &C::critic_norm_coef, "L2 coefficient of the critic loss")
      .in(Range::at_least(0))
      .add("window_lens", &C::window_lens,
           "episodes in the EpRet/EpCost window (OmniSafe's benchmark-era code: 50)")
      .in(Range::closed(1, 1e7))
      .add("checkpoint_every", &C::checkpoint_every,
           "keep checkpoints/epoch_N.json every N epochs (0: never)")
      .in(Range::at_least(0));
  // CPO (docs/parity.md 2.1).
  t.add("target_kl", MICE_FIELD(c.cpo.target_kl), "trust region delta", kCpo)
      .in(Range::above(0))
      .add("cg_iters", MICE_FIELD(c.cpo.cg_iters), "conjugate-gradient iterations", kCpo)
      .in(Range::closed(1, 1000))
      .add("cg_damping", MICE_FIELD(c.cpo.cg_damping), "damping of the Fisher matrix", kCpo)
      .in(Range::at_least(0))
      .add("line_search_steps", MICE_FIELD(c.cpo.line_search_steps), "backtracking trials", kCpo)
      .in(Range::closed(1, 1000))
      .add("line_search_decay", MICE_FIELD(c.cpo.line_search_decay), "step shrink per trial", kCpo)
      .in(Range::open(0, 1))
      .add("update_iters", MICE_FIELD(c.cpo.critic_iters), "critic passes per epoch", kCpo)
      .in(Range::closed(0, 10000))
      .add("batch_size", MICE_FIELD(c.cpo.critic_batch), "critic minibatch", kCpo)
      .in(Range::closed(1, 1e7))
      .add("max_grad_norm", MICE_FIELD(c.cpo.max_grad_norm), "critic gradient clip", kCpo)
      .in(Range::above(0))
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
  // TRPO (TRPOLag.yaml, deep/algos/trpo.hpp).
  t.add("target_kl", MICE_FIELD(c.trpo.target_kl), "trust region delta", kTrpo)
      .in(Range::above(0))
      .add("cg_iters", MICE_FIELD(c.trpo.cg_iters), "conjugate-gradient iterations", kTrpo)
      .in(Range::closed(1, 1000))
      .add("cg_damping", MICE_FIELD(c.trpo.cg_damping), "damping of the Fisher matrix", kTrpo)
      .in(Range::at_least(0))
      .add("line_search_steps", MICE_FIELD(c.trpo.line_search_steps), "backtracking trials", kTrpo)
      .in(Range::closed(1, 1000))
      .add("line_search_decay", MICE_FIELD(c.trpo.line_search_decay), "step shrink per trial",
           kTrpo)
      .in(Range::open(0, 1))
      .add("update_iters", MICE_FIELD(c.trpo.critic_iters), "critic passes per epoch", kTrpo)
      .in(Range::closed(0, 10000))
      .add("batch_size", MICE_FIELD(c.trpo.critic_batch), "critic minibatch", kTrpo)
      .in(Range::closed(1, 1e7))
      .add("max_grad_norm", MICE_FIELD(c.trpo.max_grad_norm), "critic gradient clip", kTrpo)
      .in(Range::above(0));
  // PPO-clip (docs/parity.md 3.1), then the two multipliers: the PID controller (CPPOPID)
  // and the Adam-trained one (PPOLag, lib/lagrange/lagrange.hpp).
  t.add("update_iters", MICE_FIELD(c.ppo.update_iters), "PPO passes per epoch", kPpo)
      .in(Range::closed(1, 10000))
      .add("batch_size", MICE_FIELD(c.ppo.batch_size), "minibatch", kPpo)
      .in(Range::closed(1, 1e7))
      .add("clip", MICE_FIELD(c.ppo.clip), "PPO ratio clip", kPpo)
      .in(Range::above(0))
      .add("target_kl", MICE_FIELD(c.ppo.target_kl), "KL early-stop threshold", kPpo)
      .in(Range::above(0))
      .add("kl_early_stop", MICE_FIELD(c.ppo.kl_early_stop),
           "stop the epoch's passes when KL > target_kl", kPpo)
      .add("entropy_coef", MICE_FIELD(c.ppo.entropy_coef), "entropy bonus", kPpo)
      .in(Range::at_least(0))
      .add("max_grad_norm", MICE_FIELD(c.ppo.max_grad_norm), "actor and critic gradient clip", kPpo)
      .in(Range::above(0))
      .add("actor_lr", MICE_FIELD(c.ppo.actor_lr), "actor Adam lr", kPpo)
      .in(Range::above(0))
      .add("linear_lr_decay", MICE_FIELD(c.ppo.linear_lr_decay), "actor lr decays linearly to 0",
           kPpo)
      .embed(
          "", lagrange::param_table(), [](C& c) -> lagrange::PidLagrangeParams& { return c.pid; },
          kPid)
      .embed(
          "", lagrange::lagrange_param_table(),
          [](C& c) -> lagrange::LagrangeParams& { return c.lagrange; }, kLagrange);
  // Saute's safety state and Simmer's controller (deep/algos/saute.hpp).
  t.embed(
       "", saute_param_table(), [](C& c) -> SauteParams& { return c.saute; }, kSaute)
      .embed(
          "", simmer_param_table(), [](C& c) -> SimmerParams& { return c.simmer; }, kSimmer);
  // Every algorithm with a cost critic: the twin critic and the estimation error (paper
  // section 4.1); every algorithm: the evaluation protocol (docs/deep.md "Evaluation").
  t.add("td3_cost_critic", &C::td3_cost_critic,
        "V_C = max of two independently initialized and trained cost critics", kCostCritic)
      .add("estimation_error_every", &C::estimation_error_every,
           "every N epochs: V_C(s_0) minus the Monte Carlo cost of fresh episodes (0: off)",
           kCostCritic)
      .in(Range::at_least(0))
      .add("estimation_error_episodes", &C::estimation_error_episodes,
           "fresh episodes per estimate", kCostCritic)
      .in(Range::closed(1, 1e5))
      .add("eval_every", &C::eval_every,
           "evaluate every N epochs as well as after the last (0: only after the last)")
      .in(Range::at_least(0))
      .add("eval_episodes", &C::eval_episodes,
           "episodes per evaluation, mean action and sampled each (0: no evaluation)")
      .in(Range::closed(0, 1e5))
      .add("minibatch_per_rank", &C::minibatch_per_rank,
           "under mpirun, each rank's minibatch is batch_size rows (OmniSafe's distributed "
           "update) instead of batch_size / ranks (the one-process update)");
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

void apply_assignments(TrainConfig& c, const std::vector<std::string>& assignments) {
  for (std::size_t i = 0; i < assignments.size(); ++i) {
    const std::string key = assignments[i].substr(0, assignments[i].find('='));
    for (std::size_t k = 0; k < i; ++k)
      if (assignments[k].substr(0, assignments[k].find('=')) == key)
        throw InputError("argument '" + assignments[i] + "'",
                         "key " + key + " is given twice (first as '" + assignments[k] + "')");
    apply_assignment(c, assignments[i]);
  }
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
  // Every key's range (sizes are capped before anything is allocated, docs/reliability.md),
  // then the rules between keys.
  table().check(
      c, [](const std::string& key) { return "key " + key; }, tags_of(c.algo));
  if (c.steps_per_epoch % c.num_envs != 0) bad("steps_per_epoch", "must be a multiple of num_envs");
  if (c.total_steps < c.steps_per_epoch) bad("total_steps", "must be >= steps_per_epoch");
  // The algorithm's parts check their own settings.
  const AlgorithmInfo& info = c.info();
  make_algorithm(info, c);
  if (info.mice()) validate(c.mice);
  // Saute's adapter asserts both off (saute_adapter.py _wrapper): the replaced reward is
  // a raw-units constant.
  if (info.saute()) {
    if (c.reward_normalize)
      bad("reward_normalize", "must be false for " + c.algo + " (as in OmniSafe's Saute adapter)");
    if (c.cost_normalize)
      bad("cost_normalize", "must be false for " + c.algo + " (as in OmniSafe's Saute adapter)");
  }
}

bool is_key_of(const std::string& algo, const std::string& key) {
  return table().find(key, tags_of(algo)) != nullptr;
}

bool is_known_key(const std::string& key) { return table().find(key) != nullptr; }

Json params_to_json(const TrainConfig& c) { return table().to_json(c, tags_of(c.algo)); }

void validate_ranks(const TrainConfig& c, int ranks) {
  if (ranks < 1) throw InputError("ranks", "must be >= 1");
  if (ranks == 1) return;
  if (c.info().step == PolicyStep::kCup)
    throw InputError("algo", c.algo + " runs in one process (its projection is not data-parallel)");
  if (c.num_envs < ranks)
    throw InputError("num_envs", "is " + std::to_string(c.num_envs) + ", fewer environments than " +
                                     std::to_string(ranks) +
                                     " ranks (each rank steps num_envs / ranks of them)");
  if (c.num_envs % ranks != 0)
    throw InputError("num_envs", "must be a multiple of the number of ranks (" +
                                     std::to_string(ranks) + "), got " +
                                     std::to_string(c.num_envs));
  const PolicyStep step = c.info().step;
  const Index batch = step == PolicyStep::kCpo    ? c.cpo.critic_batch
                      : step == PolicyStep::kTrpo ? c.trpo.critic_batch
                                                  : c.ppo.batch_size;
  if (!c.minibatch_per_rank && batch % ranks != 0)
    throw InputError("batch_size", "must be a multiple of the number of ranks (" +
                                       std::to_string(ranks) + "), got " + std::to_string(batch));
}

std::string describe_keys(const std::string& algo) {
  return table().describe(TrainConfig::for_algorithm(algo), tags_of(algo));
}

}  // namespace mice::deep
