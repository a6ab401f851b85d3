#include "deep/train/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "deep/envs/env.hpp"
#include "deep/train/run.hpp"
#include "lib/error.hpp"
#include "lib/stats/stats.hpp"

namespace mice::deep {

namespace {

// The evaluation protocol's seed stream of a run (the trainer's streams are 0-6).
constexpr std::uint64_t kEvalStream = 7;

// The columns of one mode in eval.csv, in order.
constexpr const char* kFields[] = {"EpRet", "EpRetStd", "EpCost", "EpCostStd", "EpLen"};

void add_mode(LogRow& row, const std::string& prefix, const EvalResult& r) {
  const double values[] = {r.ret_mean, r.ret_std, r.cost_mean, r.cost_std, r.len_mean};
  for (std::size_t k = 0; k < 5; ++k) row.set(prefix + kFields[k], values[k]);
}

// Each episode's return, cost and length as columns PREFIX EpRet/k, EpCost/k, EpLen/k.
void add_episodes(LogRow& row, const std::string& prefix, const EvalResult& r) {
  for (std::size_t k = 0; k < r.rets.size(); ++k)
    row.set(prefix + "EpRet/" + std::to_string(k), r.rets[k]);
  for (std::size_t k = 0; k < r.costs.size(); ++k)
    row.set(prefix + "EpCost/" + std::to_string(k), r.costs[k]);
  for (std::size_t k = 0; k < r.lens.size(); ++k)
    row.set(prefix + "EpLen/" + std::to_string(k), r.lens[k]);
}

Json mode_json(const EvalResult& r) {
  Json j{{"return_mean", r.ret_mean},
         {"return_std", r.ret_std},
         {"cost_mean", r.cost_mean},
         {"cost_std", r.cost_std},
         {"length_mean", r.len_mean}};
  if (!r.rets.empty()) j["returns"] = r.rets;
  if (!r.costs.empty()) j["costs"] = r.costs;
  if (!r.lens.empty()) j["lengths"] = r.lens;
  return j;
}

}  // namespace

EvalResult evaluate_policy(const Trainer& trainer, const EvalOptions& options) {
  if (options.episodes < 1) throw InputError("--episodes", "must be >= 1");
  const TrainConfig& c = trainer.config();
  const GaussianPolicy& pi = trainer.agent().policy;

  // One environment, one observation at a time; buffers sized once. Saute and Simmer:
  // the policy also sees z, which starts at 1 and follows the episode's costs with the
  // configured budget (OmniSafe's Evaluator, PKU-Alignment/omnisafe@15603dd7
  // omnisafe/evaluator.py:427-458; Simmer's controlled budget is not used there either).
  const std::unique_ptr<Env> env = make_env(load_task(c.env));
  PolicyWorkspace ws = pi.workspace(1);
  const Index d = env->obs_dim();
  RowMat raw(1, d), normalized(1, d), obs(1, pi.obs_dim()), act(1, env->act_dim());
  const bool saute = c.info().saute();
  SafetyState safety = saute ? SafetyState(c.saute, 1, false) : SafetyState();
  Vec one_reward(1), one_cost(1), shaped(1);
  const std::vector<std::uint8_t> not_done(1, 0);
  Rng noise(derive_seed(options.seed, 1));
  std::vector<double> rets, costs, lens;
  for (std::int64_t k = 0; k < options.episodes; ++k) {
    env->reset(derive_seed(options.seed, 2 + static_cast<std::uint64_t>(k)),
               std::span<double>(raw.data(), raw.size()));
    if (saute) safety.reset();
    double ret = 0, cost = 0, len = 0;
    for (;;) {
      normalize_obs(trainer.normalizer(), c.obs_normalize, raw, normalized);
      obs.leftCols(d) = normalized;
      if (saute) obs(0, d) = safety.z()[0];
      if (options.deterministic)
        act = pi.mean(obs, ws);
      else
        pi.sample(obs, noise, ws, act);
      const StepResult r = env->step(std::span<const double>(act.data(), act.size()),
                                     std::span<double>(raw.data(), raw.size()));
      ret += r.reward;
      cost += r.cost;
      len += 1;
      if (saute) {
        one_reward[0] = r.reward;
        one_cost[0] = r.cost;
        safety.step(one_reward, one_cost, not_done, shaped);
      }
      if (r.terminated || r.truncated) break;
    }
    rets.push_back(ret);
    costs.push_back(cost);
    lens.push_back(len);
  }

  // Statistics over the episodes.
  EvalResult out;
  out.episodes = options.episodes;
  out.epoch = trainer.epoch();
  out.ret_mean = stats::mean(rets);
  out.ret_std = stats::population_sd(rets);
  out.cost_mean = stats::mean(costs);
  out.cost_std = stats::population_sd(costs);
  out.len_mean = stats::mean(lens);
  out.rets = std::move(rets);
  out.costs = std::move(costs);
  out.lens = std::move(lens);
  return out;
}

EvalResult evaluate_run(const std::string& dir, const EvalOptions& options) {
  return evaluate_policy(*load_trainer(dir), options);
}

std::uint64_t eval_seed(const TrainConfig& config) { return derive_seed(config.seed, kEvalStream); }

bool eval_due(const TrainConfig& config, std::int64_t epoch) {
  if (config.eval_episodes == 0) return false;
  return epoch == config.epochs() || (config.eval_every > 0 && epoch % config.eval_every == 0);
}

EvalPoint evaluate_protocol(const Trainer& trainer) {
  const TrainConfig& c = trainer.config();
  const auto t0 = std::chrono::steady_clock::now();
  EvalPoint p;
  p.epoch = trainer.epoch();
  p.steps = trainer.epoch() * c.steps_per_epoch;
  p.seed = eval_seed(c);
  EvalOptions o;
  o.episodes = c.eval_episodes;
  o.seed = p.seed;
  o.deterministic = true;
  p.mean_action = evaluate_policy(trainer, o);
  o.deterministic = false;
  p.sampled = evaluate_policy(trainer, o);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

LogRow eval_row(const EvalPoint& p) {
  LogRow row;
  row.set("Train/Epoch", static_cast<double>(p.epoch));
  row.set("TotalEnvSteps", static_cast<double>(p.steps));
  row.set("Eval/Episodes", static_cast<double>(p.mean_action.episodes));
  add_mode(row, "Eval/MeanAction/", p.mean_action);
  add_mode(row, "Eval/Sampled/", p.sampled);
  row.set("Time/Eval", p.seconds);
  add_episodes(row, "Eval/MeanAction/", p.mean_action);
  add_episodes(row, "Eval/Sampled/", p.sampled);
  return row;
}

EvalPoint eval_point(const std::vector<std::string>& columns, const std::vector<double>& values,
                     const TrainConfig& config, const std::string& where) {
  const auto get = [&](const std::string& name) {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k] == name) return values.at(k);
    throw InputError(where, "has no column '" + name + "'");
  };
  const auto has = [&](const std::string& name) {
    return std::find(columns.begin(), columns.end(), name) != columns.end();
  };
  const auto mode = [&](const std::string& prefix, EvalResult& r) {
    double* out[] = {&r.ret_mean, &r.ret_std, &r.cost_mean, &r.cost_std, &r.len_mean};
    for (std::size_t k = 0; k < 5; ++k) *out[k] = get(prefix + kFields[k]);
    // Each episode's values, when the file has them.
    for (std::size_t k = 0; has(prefix + "EpRet/" + std::to_string(k)); ++k) {
      r.rets.push_back(get(prefix + "EpRet/" + std::to_string(k)));
      r.costs.push_back(get(prefix + "EpCost/" + std::to_string(k)));
      r.lens.push_back(get(prefix + "EpLen/" + std::to_string(k)));
    }
  };
  EvalPoint p;
  p.epoch = static_cast<std::int64_t>(get("Train/Epoch"));
  p.steps = static_cast<std::int64_t>(get("TotalEnvSteps"));
  p.seed = eval_seed(config);
  mode("Eval/MeanAction/", p.mean_action);
  mode("Eval/Sampled/", p.sampled);
  p.mean_action.episodes = p.sampled.episodes = static_cast<std::int64_t>(get("Eval/Episodes"));
  p.mean_action.epoch = p.sampled.epoch = p.epoch;
  p.seconds = get("Time/Eval");
  return p;
}

Json eval_json(const EvalPoint& p) {
  return {{"format", "mice-eval"},
          {"version", 1},
          {"epoch", p.epoch},
          {"steps", p.steps},
          {"episodes", p.mean_action.episodes},
          {"seed", p.seed},
          {"normalizer", "frozen at the epoch"},
          {"mean_action", mode_json(p.mean_action)},
          {"sampled", mode_json(p.sampled)},
          {"seconds", p.seconds}};
}

}  // namespace mice::deep
