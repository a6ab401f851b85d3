#include "deep/train/evaluate.hpp"

#include <cmath>

#include "deep/envs/velocity_env.hpp"
#include "deep/train/run.hpp"
#include "lib/error.hpp"

namespace mice::deep {

EvalResult evaluate_run(const std::string& dir, const EvalOptions& options) {
  if (options.episodes < 1) throw InputError("--episodes", "must be >= 1");
  const std::unique_ptr<Trainer> trainer = load_trainer(dir);
  const TrainConfig& c = trainer->config();
  const GaussianPolicy& pi = trainer->agent().policy;

  // One environment, one observation at a time; buffers sized once.
  VelocityEnv env(load_task(c.env));
  PolicyWorkspace ws = pi.workspace(1);
  RowMat raw(1, env.obs_dim()), obs(1, env.obs_dim()), act(1, env.act_dim());
  Rng noise(derive_seed(options.seed, 1));
  std::vector<double> rets, costs, lens;
  for (std::int64_t k = 0; k < options.episodes; ++k) {
    env.reset(derive_seed(options.seed, 2 + static_cast<std::uint64_t>(k)),
              std::span<double>(raw.data(), raw.size()));
    double ret = 0, cost = 0, len = 0;
    for (;;) {
      normalize_obs(trainer->normalizer(), c.obs_normalize, raw, obs);
      if (options.deterministic)
        act = pi.mean(obs, ws);
      else
        pi.sample(obs, noise, ws, act);
      const StepResult r = env.step(std::span<const double>(act.data(), act.size()),
                                    std::span<double>(raw.data(), raw.size()));
      ret += r.reward;
      cost += r.cost;
      len += 1;
      if (r.terminated || r.truncated) break;
    }
    rets.push_back(ret);
    costs.push_back(cost);
    lens.push_back(len);
  }

  // Statistics over the episodes.
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (const double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const auto sd = [&](const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    for (const double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  EvalResult out;
  out.episodes = options.episodes;
  out.epoch = trainer->epoch();
  out.ret_mean = mean(rets);
  out.ret_std = sd(rets);
  out.cost_mean = mean(costs);
  out.cost_std = sd(costs);
  out.len_mean = mean(lens);
  return out;
}

}  // namespace mice::deep
