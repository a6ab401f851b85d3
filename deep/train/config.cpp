#include "deep/train/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>

#include <fmt/format.h>

#include "deep/envs/tasks.hpp"
#include "lib/error.hpp"

namespace mice::deep {

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = {"cpo", "pidlag"};
  return names;
}

TrainConfig TrainConfig::for_algorithm(const std::string& algo) {
  TrainConfig c;
  if (algo == "cpo") {
    c.critic_lr = 1e-3;  // CPO.yaml model_cfgs.critic.lr (docs/parity.md 2.1)
  } else if (algo == "pidlag") {
    c.critic_lr = 3e-4;  // CPPOPID.yaml model_cfgs.critic.lr (docs/parity.md 3.1)
  } else {
    throw InputError("--algo", "unknown algorithm '" + algo + "' (known: cpo, pidlag)");
  }
  c.algo = algo;
  return c;
}

namespace {

// ---- The key table: name, type, which algorithm, meaning, and where the value lives.
enum class Type { kInt, kDouble, kBool, kString };

struct Key {
  const char* name;
  Type type;
  const char* algo;  // nullptr: every algorithm
  const char* doc;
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
Key field(const char* name, const char* algo, const char* doc, T& (*ref)(TrainConfig&)) {
  return Key{name,
             type_of<T>(),
             algo,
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
      field("env", nullptr, "task id, e.g. SafetyHopperVelocity-v1", MICE_REF(std::string, c.env)),
      Key{"seed", Type::kInt, nullptr, "run seed",
          [](const TrainConfig& c) { return Json(c.seed); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            const auto s = json_value<std::int64_t>(v, w);
            if (s < 0) throw InputError(w, "must be >= 0");
            c.seed = static_cast<std::uint64_t>(s);
          }},
      field("total_steps", nullptr, "environment steps of the run (docs/parity.md 1.6: 1e7)",
            MICE_REF(std::int64_t, c.total_steps)),
      field("steps_per_epoch", nullptr,
            "steps per epoch, all envs together (docs/parity.md 1.6: 20000)",
            MICE_REF(std::int64_t, c.steps_per_epoch)),
      field("num_envs", nullptr, "environments stepped together (vector_env_nums: 1)",
            MICE_REF(std::int64_t, c.num_envs)),
      field("threads", nullptr, "threads stepping them; results do not depend on it",
            MICE_REF(std::int64_t, c.threads)),
      field("cost_limit", nullptr, "the constraint threshold d (25)",
            MICE_REF(double, c.cost_limit)),
      field("gamma", nullptr, "discount of reward and cost (0.99)", MICE_REF(double, c.gae.gamma)),
      field("lam", nullptr, "GAE lambda, reward (0.95)", MICE_REF(double, c.gae.lam)),
      field("lam_c", nullptr, "GAE lambda, cost (0.95)", MICE_REF(double, c.gae.lam_c)),
      field("standardized_rew_adv", nullptr, "standardize the reward advantage (true)",
            MICE_REF(bool, c.gae.standardize_reward_adv)),
      field("standardized_cost_adv", nullptr, "centre the cost advantage (true)",
            MICE_REF(bool, c.gae.center_cost_adv)),
      field("obs_normalize", nullptr, "running observation normalization (true)",
            MICE_REF(bool, c.obs_normalize)),
      field("critic_lr", nullptr, "Adam lr of the critics (CPO 1e-3, CPPOPID 3e-4)",
            MICE_REF(double, c.critic_lr)),
      field("critic_norm_coef", nullptr, "L2 coefficient of the critic loss (1e-3)",
            MICE_REF(double, c.critic_norm_coef)),
      field("window_lens", nullptr, "episodes in the EpRet/EpCost window (100)",
            MICE_REF(std::int64_t, c.window_lens)),
      field("checkpoint_every", nullptr, "keep checkpoints/epoch_N.json every N epochs (0: never)",
            MICE_REF(std::int64_t, c.checkpoint_every)),
      // CPO (docs/parity.md 2.1).
      field("target_kl", "cpo", "trust region delta (0.01)", MICE_REF(double, c.cpo.target_kl)),
      field("cg_iters", "cpo", "conjugate-gradient iterations (15)", MICE_REF(int, c.cpo.cg_iters)),
      field("cg_damping", "cpo", "damping of the Fisher matrix (0.1)",
            MICE_REF(double, c.cpo.cg_damping)),
      field("line_search_steps", "cpo", "backtracking trials (20)",
            MICE_REF(int, c.cpo.line_search_steps)),
      field("line_search_decay", "cpo", "step shrink per trial (0.8)",
            MICE_REF(double, c.cpo.line_search_decay)),
      field("update_iters", "cpo", "critic passes per epoch (10)",
            MICE_REF(int, c.cpo.critic_iters)),
      field("batch_size", "cpo", "critic minibatch (128)", MICE_REF(Index, c.cpo.critic_batch)),
      field("max_grad_norm", "cpo", "critic gradient clip (40)",
            MICE_REF(double, c.cpo.max_grad_norm)),
      Key{"cpo_projection", Type::kString, "cpo",
          "empty clamp interval: exclude_empty (default, correct), torch_clamp (OmniSafe), "
          "lower_end (safety-starter-agents)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.projection)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.projection = cpo_projection_from_string(json_value<std::string>(v, w), w);
          }},
      Key{"cpo_dual", Type::kString, "cpo",
          "sign of r in the dual: exact (default, the dual of the linearized problem) or "
          "omnisafe (OmniSafe's r, see docs/deep.md)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.dual)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.dual = cpo_dual_form_from_string(json_value<std::string>(v, w), w);
          }},
      Key{"cpo_cost_scale", Type::kString, "cpo",
          "constraint value c: episode (J_C - d, OmniSafe, default) or per_step "
          "((J_C - d) / EpLen, safety-starter-agents)",
          [](const TrainConfig& c) { return Json(to_string(c.cpo.cost_scale)); },
          [](TrainConfig& c, const Json& v, const std::string& w) {
            c.cpo.cost_scale = cpo_cost_scale_from_string(json_value<std::string>(v, w), w);
          }},
      // CPPOPID (docs/parity.md 3.1).
      field("update_iters", "pidlag", "PPO passes per epoch (40)",
            MICE_REF(int, c.pidlag.update_iters)),
      field("batch_size", "pidlag", "minibatch (64)", MICE_REF(Index, c.pidlag.batch_size)),
      field("clip", "pidlag", "PPO ratio clip (0.2)", MICE_REF(double, c.pidlag.clip)),
      field("target_kl", "pidlag", "KL early-stop threshold (0.02)",
            MICE_REF(double, c.pidlag.target_kl)),
      field("kl_early_stop", "pidlag", "stop the epoch's passes when KL > target_kl (true)",
            MICE_REF(bool, c.pidlag.kl_early_stop)),
      field("entropy_coef", "pidlag", "entropy bonus (0)", MICE_REF(double, c.pidlag.entropy_coef)),
      field("max_grad_norm", "pidlag", "actor and critic gradient clip (40)",
            MICE_REF(double, c.pidlag.max_grad_norm)),
      field("actor_lr", "pidlag", "actor Adam lr (3e-4)", MICE_REF(double, c.pidlag.actor_lr)),
      field("linear_lr_decay", "pidlag", "actor lr decays linearly to 0 (true)",
            MICE_REF(bool, c.pidlag.linear_lr_decay)),
      field("pid_kp", "pidlag", "PID proportional gain (0.1)", MICE_REF(double, c.pidlag.pid.kp)),
      field("pid_ki", "pidlag", "PID integral gain (0.01)", MICE_REF(double, c.pidlag.pid.ki)),
      field("pid_kd", "pidlag", "PID derivative gain (0.01)", MICE_REF(double, c.pidlag.pid.kd)),
      field("pid_d_delay", "pidlag", "derivative delay in updates (10)",
            MICE_REF(int, c.pidlag.pid.d_delay)),
      field("pid_delta_p_ema_alpha", "pidlag", "EMA factor of the error (0.95)",
            MICE_REF(double, c.pidlag.pid.delta_p_ema_alpha)),
      field("pid_delta_d_ema_alpha", "pidlag", "EMA factor of the cost (0.95)",
            MICE_REF(double, c.pidlag.pid.delta_d_ema_alpha)),
      field("sum_norm", "pidlag", "sum_norm (true)", MICE_REF(bool, c.pidlag.pid.sum_norm)),
      field("diff_norm", "pidlag", "diff_norm: clip I and lambda to [0, 1] (false)",
            MICE_REF(bool, c.pidlag.pid.diff_norm)),
      field("penalty_max", "pidlag", "lambda cap without sum_norm/diff_norm (100)",
            MICE_REF(double, c.pidlag.pid.penalty_max)),
      field("lagrangian_multiplier_init", "pidlag", "initial I term (0.001)",
            MICE_REF(double, c.pidlag.pid.multiplier_init)),
  };
  return table;
}

#undef MICE_REF

bool applies(const Key& k, const std::string& algo) { return !k.algo || algo == k.algo; }

const Key& find_key(const std::string& name, const std::string& algo, const std::string& where) {
  for (const Key& k : keys())
    if (name == k.name && applies(k, algo)) return k;
  std::string known;
  for (const Key& k : keys())
    if (applies(k, algo)) known += (known.empty() ? "" : ", ") + std::string(k.name);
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
  if (c.steps_per_epoch < 1) bad("steps_per_epoch", "must be >= 1");
  if (c.num_envs < 1) bad("num_envs", "must be >= 1");
  if (c.steps_per_epoch % c.num_envs != 0) bad("steps_per_epoch", "must be a multiple of num_envs");
  if (c.total_steps < c.steps_per_epoch) bad("total_steps", "must be >= steps_per_epoch");
  if (c.threads < 1) bad("threads", "must be >= 1");
  if (!(c.cost_limit >= 0)) bad("cost_limit", "must be >= 0");
  if (!(c.gae.gamma >= 0 && c.gae.gamma < 1)) bad("gamma", "must be in [0, 1)");
  if (!(c.gae.lam >= 0 && c.gae.lam <= 1)) bad("lam", "must be in [0, 1]");
  if (!(c.gae.lam_c >= 0 && c.gae.lam_c <= 1)) bad("lam_c", "must be in [0, 1]");
  if (!(c.critic_lr > 0)) bad("critic_lr", "must be > 0");
  if (!(c.critic_norm_coef >= 0)) bad("critic_norm_coef", "must be >= 0");
  if (c.window_lens < 1) bad("window_lens", "must be >= 1");
  if (c.checkpoint_every < 0) bad("checkpoint_every", "must be >= 0");
  // The algorithms check their own parameter structs.
  if (c.algo == "cpo")
    Cpo{c.cpo};
  else
    PidLag{c.pidlag};
}

Json params_to_json(const TrainConfig& c) {
  Json j = Json::object();
  for (const Key& k : keys())
    if (applies(k, c.algo)) j[k.name] = k.get(c);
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
  const bool cpo = c.algo == "cpo";
  const Index batch = cpo ? c.cpo.critic_batch : c.pidlag.batch_size;
  if (batch % ranks != 0)
    throw InputError("batch_size", "must be a multiple of the number of ranks (" +
                                       std::to_string(ranks) + "), got " + std::to_string(batch));
}

std::string describe_keys(const std::string& algo) {
  const TrainConfig c = TrainConfig::for_algorithm(algo);
  std::string out;
  for (const Key& k : keys())
    if (applies(k, algo)) out += fmt::format("  {:<28} {:<8} {}\n", k.name, k.get(c).dump(), k.doc);
  return out;
}

}  // namespace mice::deep
