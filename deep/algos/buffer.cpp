#include "deep/algos/buffer.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::deep {

RolloutBuffer::RolloutBuffer(Index num_envs, Index steps_per_env, Index obs_dim, Index act_dim)
    : num_envs_(num_envs), steps_(steps_per_env) {
  if (num_envs < 1 || steps_per_env < 1)
    throw InputError("rollout buffer", "needs at least one environment and one step");
  const Index n = size();
  obs_.resize(n, obs_dim);
  act_.resize(n, act_dim);
  for (Vec* v : {&logp_, &rew_, &cost_, &raw_cost_, &val_r_, &val_c_, &adv_r_, &adv_c_, &ret_r_,
                 &ret_c_, &intr_, &cost_ei_})
    v->setZero(n);
  path_start_.assign(static_cast<std::size_t>(num_envs), 0);
}

void RolloutBuffer::clear() { std::fill(path_start_.begin(), path_start_.end(), 0); }

void RolloutBuffer::store(Index e, Index t, double log_prob, double reward, double cost,
                          double value_r, double value_c) {
  store(e, t, log_prob, reward, cost);
  val_r_[row(e, t)] = value_r;
  val_c_[row(e, t)] = value_c;
}

void RolloutBuffer::store(Index e, Index t, double log_prob, double reward, double cost) {
  store(e, t, log_prob, reward, cost, cost);
}

void RolloutBuffer::store(Index e, Index t, double log_prob, double reward, double cost,
                          double raw_cost) {
  const Index i = row(e, t);
  logp_[i] = log_prob;
  rew_[i] = reward;
  cost_[i] = cost;
  raw_cost_[i] = raw_cost;
}

// delta_t = x_t + gamma V(s_{t+1}) - V(s_t); A_t = sum_k (gamma lam)^k delta_{t+k};
// target_t = A_t + V(s_t) (docs/parity.md 1.4).
void RolloutBuffer::gae(const Vec& x, const Vec& v, Index begin, Index end, double last,
                        double gamma, double lam, Vec& adv, Vec& ret) {
  double next_value = last, running = 0.0;
  for (Index i = end - 1; i >= begin; --i) {
    const double delta = x[i] + gamma * next_value - v[i];
    running = delta + gamma * lam * running;
    adv[i] = running;
    ret[i] = running + v[i];
    next_value = v[i];
  }
}

void RolloutBuffer::finish_path(Index e, Index t_end, double last_value_r, double last_value_c,
                                const GaeParams& params) {
  const auto ue = static_cast<std::size_t>(e);
  const Index begin = row(e, path_start_[ue]), end = row(e, t_end) + 1;
  gae(rew_, val_r_, begin, end, last_value_r, params.gamma, params.lam, adv_r_, ret_r_);
  if (use_intrinsic_) {
    // Eq. 19: the cost GAE on c^E + c^I.
    cost_ei_.segment(begin, end - begin) =
        cost_.segment(begin, end - begin) + intr_.segment(begin, end - begin);
    gae(cost_ei_, val_c_, begin, end, last_value_c, params.gamma, params.lam_c, adv_c_, ret_c_);
  } else {
    gae(cost_, val_c_, begin, end, last_value_c, params.gamma, params.lam_c, adv_c_, ret_c_);
  }
  path_start_[ue] = t_end + 1;
}

Index RolloutBuffer::finished_rows() const {
  Index n = 0;
  for (const Index f : path_start_) n += f;  // steps before each open path are finished
  return n;
}

void RolloutBuffer::normalize_advantages(const GaeParams& params, Comm& comm) {
  if (finished_rows() != size())
    throw NumericalError("rollout buffer: normalize_advantages before every path was finished");
  // Rows of every rank (two passes: the mean, then the squared deviations from it).
  const double n = comm.sum(static_cast<double>(size()));
  if (params.standardize_reward_adv) {
    const double mean = comm.sum(adv_r_.sum()) / n;
    const double std = std::sqrt(comm.sum((adv_r_.array() - mean).square().sum()) / n);
    adv_r_ = (adv_r_.array() - mean) / (std + 1e-8);
  }
  if (params.center_cost_adv) adv_c_.array() -= comm.sum(adv_c_.sum()) / n;
}

}  // namespace mice::deep
