#include "deep/train/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>

#include <fmt/format.h>

#include "deep/envs/tasks.hpp"
#include "lib/error.hpp"

namespace mice::deep {

TrainConfig TrainConfig::for_algorithm(const std::string& algo) {
  TrainConfig c;
  const AlgorithmInfo& info = find_algorithm(algo);
  c.critic_lr = info.critic_lr;
  c.algo = info.name;
  return c;
}

namespace {

// ---- The key table: name, type, which algorithm, meaning, and where the value lives.
enum class Type { kInt, kDouble, kBool, kString };

// Which algorithms a key belongs to.
enum class Group { kAll, kCpo, kPidLag, kMice };

struct Key {
  std::string name;
  Type type;
  Group group;
  std::string doc;
  std::function<Json(const TrainConfig&)> get;
  std::function<void(TrainConfig&, const Json&, const std::string&)> set;
};

// Reads a JSON value of the key's type (numbers finite; integers for int keys).
template <typename T>
T json_value(const Json& v, const std::string& where) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw InputError(where, "expected true or false");
    return v.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw InputError(where, "expected a string");
    return v.get<std::string>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw InputError(where, "expected an integer");
    return static_cast<T>(v.get<std::int64_t>());
  } else {
    if (!v.is_number()) throw InputError(where, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw InputError(where, "must be a finite number");
    return d;
  }
}

template <typename T>
constexpr Type type_of() {
  if constexpr (std::is_same_v<T, bool>)
    return Type::kBool;
  else if constexpr (std::is_same_v<T, std::string>)
    return Type::kString;
  else if constexpr (std::is_integral_v<T>)
    return Type::kInt;
  else
    return Type::kDouble;
}

// A key stored directly in a field of the config.
template <typename T>
Key field(const char* name, Group group, const char* doc, T& (*ref)(TrainConfig&)) {
  return Key{name,
             type_of<T>(),
             group,
             doc,
             [ref](const TrainConfig& c) { return Json(ref(const_cast<TrainConfig&>(c))); },
             [ref](TrainConfig& c, const Json& v, const std::string& where) {
               ref(c) = json_value<T>(v, where);
             }};
}

#define MICE_REF(T, expr) +[](TrainConfig& c) -> T& { return expr; }

const std::vector<Key>& keys() {
  static const std::vector<Key> table = {
      // Run and environment.
      field("env", Group::kAll, "task id, e.g. SafetyHopperVelocity-v1 or SafetyPointGoal1-v0",
            MICE_REF(std::string, c.env)),
      Key{"seed", Type::kInt, Group::kAll, "run seed",
          [](const TrainConfig& c) { return Json(c.seed); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            const auto s = json_value<std::int64_t>(v, w);
            if (s < 0) throw InputError(w, "must be >= 0");
            c.seed = static_cast<std::uint64_t>(s);
          }},
      field("total_steps", Group::kAll, "environment steps of the run (docs/parity.md 1.6: 1e7)",
            MICE_REF(std::int64_t, c.total_steps)),
      field("steps_per_epoch", Group::kAll,
            "steps per epoch, all envs together (docs/parity.md 1.6: 20000)",
            MICE_REF(std::int64_t, c.steps_per_epoch)),
      field("num_envs", Group::kAll, "environments stepped together (vector_env_nums: 1)",
            MICE_REF(std::int64_t, c.num_envs)),
      field("threads", Group::kAll, "threads stepping them; results do not depend on it",
            MICE_REF(std::int64_t, c.threads)),
      Key{"precision", Type::kString, Group::kAll,
          "network arithmetic: float (layers in float; parameters, Adam and CPO's solve in "
          "double; OmniSafe's float32, about 2x faster) or double",
          [](const TrainConfig& c) { return Json(nn::to_string(c.precision)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.precision = nn::precision_from_string(json_value<std::string>(v, w), w);
          }},
      field("cost_limit", Group::kAll, "the constraint threshold d (25)",
            MICE_REF(double, c.cost_limit)),
      field("gamma", Group::kAll, "discount of reward and cost (0.99)",
            MICE_REF(double, c.gae.gamma)),
      field("lam", Group::kAll, "GAE lambda, reward (0.95)", MICE_REF(double, c.gae.lam)),
      field("lam_c", Group::kAll, "GAE lambda, cost (0.95)", MICE_REF(double, c.gae.lam_c)),
      field("standardized_rew_adv", Group::kAll, "standardize the reward advantage (true)",
            MICE_REF(bool, c.gae.standardize_reward_adv)),
      field("standardized_cost_adv", Group::kAll, "centre the cost advantage (true)",
            MICE_REF(bool, c.gae.center_cost_adv)),
      field("obs_normalize", Group::kAll, "running observation normalization (true)",
            MICE_REF(bool, c.obs_normalize)),
      field("critic_lr", Group::kAll, "Adam lr of the critics (CPO 1e-3, CPPOPID 3e-4)",
            MICE_REF(double, c.critic_lr)),
      field("critic_norm_coef", Group::kAll, "L2 coefficient of the critic loss (1e-3)",
            MICE_REF(double, c.critic_norm_coef)),
      field("window_lens", Group::kAll,
            "episodes in the EpRet/EpCost window (100; OmniSafe's benchmark-era code: 50)",
            MICE_REF(std::int64_t, c.window_lens)),
      field("checkpoint_every", Group::kAll,
            "keep checkpoints/epoch_N.json every N epochs (0: never)",
            MICE_REF(std::int64_t, c.checkpoint_every)),
      // CPO (docs/parity.md 2.1).
      field("target_kl", Group::kCpo, "trust region delta (0.01)",
            MICE_REF(double, c.cpo.target_kl)),
      field("cg_iters", Group::kCpo, "conjugate-gradient iterations (15)",
            MICE_REF(int, c.cpo.cg_iters)),
      field("cg_damping", Group::kCpo, "damping of the Fisher matrix (0.1)",
            MICE_REF(double, c.cpo.cg_damping)),
      field("line_search_steps", Group::kCpo, "backtracking trials (20)",
            MICE_REF(int, c.cpo.line_search_steps)),
      field("line_search_decay", Group::kCpo, "step shrink per trial (0.8)",
            MICE_REF(double, c.cpo.line_search_decay)),
      field("update_iters", Group::kCpo, "critic passes per epoch (10)",
            MICE_REF(int, c.cpo.critic_iters)),
      field("batch_size", Group::kCpo, "critic minibatch (128)",
            MICE_REF(Index, c.cpo.critic_batch)),
      field("max_grad_norm", Group::kCpo, "critic gradient clip (40)",
            MICE_REF(double, c.cpo.max_grad_norm)),
      Key{"cpo_projection", Type::kString, Group::kCpo,
          "empty clamp interval: exclude_empty (default, correct), torch_clamp (OmniSafe), "
          "lower_end (safety-starter-agents)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.projection)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.projection = cpo_projection_from_string(json_value<std::string>(v, w), w);
          }},
      Key{"cpo_dual", Type::kString, Group::kCpo,
          "sign of r in the dual: exact (default, the dual of the linearized problem) or "
          "omnisafe (OmniSafe's r, see docs/deep.md)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.dual)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.dual = cpo_dual_form_from_string(json_value<std::string>(v, w), w);
          }},
      Key{"cpo_cost_scale", Type::kString, Group::kCpo,
          "constraint value c: episode (J_C - d, OmniSafe, default) or per_step "
          "((J_C - d) / EpLen, safety-starter-agents)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.cost_scale)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.cost_scale = cpo_cost_scale_from_string(json_value<std::string>(v, w), w);
          }},
      // CPPOPID (docs/parity.md 3.1).
      field("update_iters", Group::kPidLag, "PPO passes per epoch (40)",
            MICE_REF(int, c.pidlag.update_iters)),
      field("batch_size", Group::kPidLag, "minibatch (64)", MICE_REF(Index, c.pidlag.batch_size)),
      field("clip", Group::kPidLag, "PPO ratio clip (0.2)", MICE_REF(double, c.pidlag.clip)),
      field("target_kl", Group::kPidLag, "KL early-stop threshold (0.02)",
            MICE_REF(double, c.pidlag.target_kl)),
      field("kl_early_stop", Group::kPidLag, "stop the epoch's passes when KL > target_kl (true)",
            MICE_REF(bool, c.pidlag.kl_early_stop)),
      field("entropy_coef", Group::kPidLag, "entropy bonus (0)",
            MICE_REF(double, c.pidlag.entropy_coef)),
      field("max_grad_norm", Group::kPidLag, "actor and critic gradient clip (40)",
            MICE_REF(double, c.pidlag.max_grad_norm)),
      field("actor_lr", Group::kPidLag, "actor Adam lr (3e-4)",
            MICE_REF(double, c.pidlag.actor_lr)),
      field("linear_lr_decay", Group::kPidLag, "actor lr decays linearly to 0 (true)",
            MICE_REF(bool, c.pidlag.linear_lr_decay)),
      field("pid_kp", Group::kPidLag, "PID proportional gain (0.1)",
            MICE_REF(double, c.pidlag.pid.kp)),
      field("pid_ki", Group::kPidLag, "PID integral gain (0.01)",
            MICE_REF(double, c.pidlag.pid.ki)),
      field("pid_kd", Group::kPidLag, "PID derivative gain (0.01)",
            MICE_REF(double, c.pidlag.pid.kd)),
      field("pid_d_delay", Group::kPidLag, "derivative delay in updates (10)",
            MICE_REF(int, c.pidlag.pid.d_delay)),
      field("pid_delta_p_ema_alpha", Group::kPidLag, "EMA factor of the error (0.95)",
            MICE_REF(double, c.pidlag.pid.delta_p_ema_alpha)),
      field("pid_delta_d_ema_alpha", Group::kPidLag, "EMA factor of the cost (0.95)",
            MICE_REF(double, c.pidlag.pid.delta_d_ema_alpha)),
      field("sum_norm", Group::kPidLag, "sum_norm (true)", MICE_REF(bool, c.pidlag.pid.sum_norm)),
      field("diff_norm", Group::kPidLag, "diff_norm: clip I and lambda to [0, 1] (false)",
            MICE_REF(bool, c.pidlag.pid.diff_norm)),
      field("penalty_max", Group::kPidLag, "lambda cap without sum_norm/diff_norm (100)",
            MICE_REF(double, c.pidlag.pid.penalty_max)),
      field("lagrangian_multiplier_init", Group::kPidLag, "initial I term (0.001)",
            MICE_REF(double, c.pidlag.pid.multiplier_init)),
      field("td3_cost_critic", Group::kAll,
            "V_C = max of two independently initialized and trained cost critics (false)",
            MICE_REF(bool, c.td3_cost_critic)),
      // Cost-value estimation error (paper section 4.1), every algorithm.
      field("estimation_error_every", Group::kAll,
            "every N epochs: V_C(s_0) minus the Monte Carlo cost of fresh episodes (0: off)",
            MICE_REF(std::int64_t, c.estimation_error_every)),
      field("estimation_error_episodes", Group::kAll, "fresh episodes per estimate (10)",
            MICE_REF(std::int64_t, c.estimation_error_episodes)),
      // Evaluation protocol (docs/deep.md "Evaluation"), every algorithm.
      field("eval_every", Group::kAll,
            "evaluate every N epochs as well as after the last (0: only after the last)",
            MICE_REF(std::int64_t, c.eval_every)),
      field("eval_episodes", Group::kAll,
            "episodes per evaluation, mean action and sampled each (10; 0: no evaluation)",
            MICE_REF(std::int64_t, c.eval_episodes)),
      // MICE (docs/deep.md): how the cost model enters the update, then every key of the
      // cost model itself as mice.<key>.
      Key{"mice.constraint_offset", Type::kString, Group::kMice,
          "constraint value J_C - d + offset: intrinsic (I_hat_k, default) or none (eq. 22)",
          [](const TrainConfig& c) { return Json(to_string(c.mice.offset)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.mice.offset = constraint_offset_from_string(json_value<std::string>(v, w), w);
          }},
      field("mice.constant", Group::kMice,
            "> 0: figure 6 ablation, this constant in the cost value instead of c^I (0: off)",
            MICE_REF(double, c.mice.constant)),
  };
  return table;
}

#undef MICE_REF

// The cost model's keys (lib/cost_model/params.hpp, one table there) as mice.<key>: set
// through cost::set_key, read back through cost::to_json.
const std::vector<Key>& cost_model_keys() {
  static const std::vector<Key> table = [] {
    std::vector<Key> out;
    const Json defaults = cost::to_json(cost::CostModelParams{});
    for (const auto& [name, value] : defaults.items()) {
      const Type type = value.is_string()           ? Type::kString
                        : value.is_number_integer() ? Type::kInt
                                                    : Type::kDouble;
      const std::string key = name;
      out.push_back(Key{"mice." + key, type, Group::kMice, cost::key_doc(key),
                        [key](const TrainConfig& c) { return cost::to_json(c.mice.model).at(key); },
                        [key](TrainConfig& c, const Json& v, const std::string& w) {
                          const std::string text = v.is_string() ? v.get<std::string>() : v.dump();
                          if (!v.is_string() && !v.is_number())
                            throw InputError(w, "expected a number or a name");
                          try {
                            cost::set_key(c.mice.model, key, text);
                          } catch (const InputError& e) {
                            throw InputError(w, e.what());
                          }
                        }});
    }
    return out;
  }();
  return table;
}

// Every key: the table above, then the cost model's.
const std::vector<const Key*>& all_keys() {
  static const std::vector<const Key*> list = [] {
    std::vector<const Key*> out;
    for (const Key& k : keys()) out.push_back(&k);
    for (const Key& k : cost_model_keys()) out.push_back(&k);
    return out;
  }();
  return list;
}

bool applies(const Key& k, const std::string& algo) {
  const AlgorithmInfo& info = find_algorithm(algo, "algo");
  switch (k.group) {
    case Group::kAll:
      return true;
    case Group::kCpo:
      return info.family == Family::kCpo;
    case Group::kPidLag:
      return info.family == Family::kPidLag;
    case Group::kMice:
      return info.mice;
  }
  return false;
}

const Key& find_key(const std::string& name, const std::string& algo, const std::string& where) {
  for (const Key* k : all_keys())
    if (name == k->name && applies(*k, algo)) return *k;
  std::string known;
  for (const Key* k : all_keys())
    if (applies(*k, algo)) known += (known.empty() ? "" : ", ") + k->name;
  throw InputError(where, "unknown key '" + name + "' for " + algo + " (known: " + known + ")");
}

// Text to the JSON value of a key's type, with a message naming the key.
Json parse_text(const Key& k, const std::string& text, const std::string& where) {
  const std::string what = where + ": key " + k.name;
  switch (k.type) {
    case Type::kString:
      return Json(text);
    case Type::kBool:
      if (text == "true" || text == "1") return Json(true);
      if (text == "false" || text == "0") return Json(false);
      throw InputError(what, "expected true or false, got '" + text + "'");
    case Type::kInt: {
      errno = 0;
      char* end = nullptr;
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno == ERANGE) {
        // Accept integral floating notation such as 1e7.
        const double d = std::strtod(text.c_str(), &end);
        if (!text.empty() && *end == '\0' && std::isfinite(d) && d == std::floor(d) &&
            std::abs(d) < 9e15)
          return Json(static_cast<std::int64_t>(d));
        throw InputError(what, "expected an integer, got '" + text + "'");
      }
      return Json(static_cast<std::int64_t>(v));
    }
    case Type::kDouble: {
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0')
        throw InputError(what, "expected a number, got '" + text + "'");
      if (!std::isfinite(d)) throw InputError(what, "must be a finite number, got '" + text + "'");
      return Json(d);
    }
  }
  return Json();
}

}  // namespace

void set_key(TrainConfig& c, const std::string& key, const std::string& value,
             const std::string& where) {
  const Key& k = find_key(key, c.algo, where);
  k.set(c, parse_text(k, value, where), where + ": key " + key);
}

void apply_assignment(TrainConfig& c, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("argument '" + assignment + "'", "expected key=value");
  set_key(c, assignment.substr(0, eq), assignment.substr(eq + 1), "argument '" + assignment + "'");
}

void apply_json(TrainConfig& c, const Json& j, const std::string& where) {
  const Json& obj = j.is_object() && j.contains("params") ? j.at("params") : j;
  if (!obj.is_object()) throw InputError(where, "expected a JSON object of key: value");
  for (const auto& [name, value] : obj.items()) {
    const Key& k = find_key(name, c.algo, where);
    k.set(c, value, where + ": key " + name);
  }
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

Json params_to_json(const TrainConfig& c) {
  Json j = Json::object();
  for (const Key* k : all_keys())
    if (applies(*k, c.algo)) j[k->name] = k->get(c);
  return j;
}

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
  const TrainConfig c = TrainConfig::for_algorithm(algo);
  std::string out;
  for (const Key* k : all_keys())
    if (applies(*k, algo))
      out += fmt::format("  {:<28} {:<8} {}\n", k->name, k->get(c).dump(), k->doc);
  return out;
}

}  // namespace mice::deep
