#include "deep/train/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>

#include "deep/algos/cpo.hpp"
#include "deep/algos/ppo.hpp"
#include "lib/error.hpp"

namespace mice::deep {

namespace {

// Seed streams of a run (derive_seed(config.seed, stream)); 7 is the evaluation
// protocol's (evaluate.cpp).
constexpr std::uint64_t kInitStream = 0, kSampleStream = 1, kUpdateStream = 2, kEnvStream = 3,
                        kMiceStream = 4, kEstimateEnvStream = 5, kEstimateSampleStream = 6;

// 2: one action stream per environment and one update stream per rank, and the rank count.
constexpr std::int64_t kCheckpointVersion = 2;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

GaussianPolicyParams policy_params(const TrainConfig& c) {
  GaussianPolicyParams p;
  p.kl_reduction = c.info().kl;  // the algorithm's (registry.cpp)
  return p;
}

}  // namespace

std::unique_ptr<Algorithm> make_algorithm(const TrainConfig& config) {
  return make_algorithm(config.info(), config);
}

void normalize_obs(const RunningNormalizer& n, bool enabled, const RowMat& in, RowMat& out) {
  if (enabled)
    n.normalize(in, out);
  else
    out = in;
}

Trainer::Trainer(const TrainConfig& config, Comm& comm)
    : config_((validate(config), validate_ranks(config, comm.size()), config)),
      comm_(&comm),
      first_env_(config.num_envs / comm.size() * comm.rank()),
      pool_(std::make_shared<ThreadPool>(static_cast<int>(config.threads))),
      env_(load_task(config.env), config.num_envs / comm.size(), pool_),
      algo_(make_algorithm(config)),
      normalizer_(env_.obs_dim()),
      reward_norm_(1),
      cost_norm_(1),
      window_(static_cast<std::size_t>(config.window_lens)),
      buffer_(config.num_envs / comm.size(), config.steps_per_epoch / config.num_envs,
              env_.obs_dim() + (config.info().saute() ? 1 : 0), env_.act_dim()),
      // Rank 0 keeps the one-process stream, so a one-rank run is the plain run.
      update_rng_(comm.rank() == 0 ? derive_seed(config.seed, kUpdateStream)
                                   : derive_seed(derive_seed(config.seed, kUpdateStream),
                                                 static_cast<std::uint64_t>(comm.rank()))) {
  // Test hook: MICE_FAULT_NAN_EPOCH=k puts a NaN into the policy after epoch k's update.
  if (const char* f = std::getenv("MICE_FAULT_NAN_EPOCH")) fault_epoch_ = std::atoll(f);

  // Every rank must run the same configuration.
  const std::vector<std::string> all = comm.allgather(params_to_json(config).dump());
  for (std::size_t r = 1; r < all.size(); ++r)
    if (all[r] != all[0])
      throw InputError("ranks", "rank " + std::to_string(r) +
                                    " has another configuration than rank 0 (every rank must "
                                    "be started with the same keys)");

  // One action stream per environment, by its global index.
  for (Index e = 0; e < env_.num_envs(); ++e)
    sample_rngs_.emplace_back(derive_seed(derive_seed(config.seed, kSampleStream),
                                          static_cast<std::uint64_t>(first_env_ + e)));

  // Networks with PyTorch's default init (docs/parity.md 1.3), drawn from the init stream.
  // Saute's networks see the observation and z (one more input).
  const Index in_dim = buffer_.obs().cols();
  Rng init(derive_seed(config.seed, kInitStream));
  agent_.policy = GaussianPolicy(in_dim, env_.act_dim(), policy_params(config));
  agent_.policy.init(init);
  CriticParams cp;
  cp.weight_decay = config.critic_norm_coef;
  agent_.reward_critic = Critic(in_dim, cp);
  agent_.cost_critic = Critic(in_dim, cp);
  agent_.use_cost = config.info().cost_critic();
  agent_.reward_critic.init(init);
  agent_.cost_critic.init(init);
  const nn::AdamParams adam{.lr = config.critic_lr};
  agent_.reward_opt = nn::Adam(agent_.reward_critic.num_params(), adam);
  agent_.cost_opt = nn::Adam(agent_.cost_critic.num_params(), adam);
  if (config.td3_cost_critic) {
    // Drawn after the others, so every other initial weight is the single critic's.
    agent_.twin_cost = true;
    agent_.cost_critic2 = Critic(in_dim, cp);
    agent_.cost_critic2.init(init);
    agent_.cost_opt2 = nn::Adam(agent_.cost_critic2.num_params(), adam);
  }
  // Every workspace made from here on computes in the run's precision.
  for (Critic* critic : {&agent_.reward_critic, &agent_.cost_critic, &agent_.cost_critic2})
    critic->set_precision(config.precision);
  agent_.policy.set_precision(config.precision);

  // Rollout scratch. A path ends at most once per step of each environment; a
  // bootstrap observation is needed per truncation (at most one per max_episode_steps
  // steps, every epoch starts from a reset) and per environment at the epoch's end.
  const Index n = env_.num_envs(), steps = buffer_.steps_per_env();
  pws_ = agent_.policy.workspace(n);
  values_ = ChunkedBatch(nullptr, &agent_.reward_critic, buffer_.size());
  obs_.resize(n, in_dim);
  act_.resize(n, env_.act_dim());
  final_raw_.resize(1, env_.obs_dim());
  final_obs_.resize(1, in_dim);
  const Index max_steps = std::max(1, env_.task().spec().max_episode_steps);
  boot_obs_.resize(n * (steps / max_steps + 1), in_dim);
  for (Vec* v : {&logp_, &ep_ret_, &ep_cost_, &ep_len_, &step_r_, &step_c_}) v->setZero(n);
  step_in_.setZero(n, 1);
  step_out_.setZero(n, 1);
  if (comm.size() > 1) global_step_.setZero(config.num_envs, 1);
  boot_r_.setZero(boot_obs_.rows());
  boot_c_.setZero(boot_obs_.rows());
  path_ends_.reserve(static_cast<std::size_t>(buffer_.size()));
  spans_.reserve(static_cast<std::size_t>(buffer_.size()));

  // MICE: the cost model's run data, and the cost GAE on c^E + c^I (eq. 19).
  if (config.info().mice()) {
    mice_ = make_mice();
    mice_begin_.reserve(static_cast<std::size_t>(n));
    buffer_.use_intrinsic(true);
  }

  // Saute and Simmer: every environment's safety state, and the scratch of its input.
  if (config.info().saute()) {
    saute_ = std::make_unique<SafetyState>(
        config.saute, n, config.info().shaping == CostShaping::kSimmer, config.simmer);
    obs_scratch_.setZero(n, env_.obs_dim());
    final_scratch_.setZero(1, env_.obs_dim());
    done_.assign(static_cast<std::size_t>(n), 0);
  }

  // The estimation error's fresh episodes run side by side, one environment each.
  if (config.estimation_error_every > 0) {
    const Index m = config.estimation_error_episodes;
    est_env_ = std::make_unique<VectorEnv>(load_task(config.env), m, pool_);
    est_rngs_.resize(static_cast<std::size_t>(m));
    est_pws_ = agent_.policy.workspace(m);
    est_values_ = ChunkedBatch(nullptr, &agent_.cost_critic, m);
    est_obs_.resize(m, env_.obs_dim());
    est_act_.resize(m, env_.act_dim());
    est_logp_.setZero(m);
    est_v_r_.setZero(m);
    est_v_c_.setZero(m);
    est_cost_.setZero(m);
    est_done_.assign(static_cast<std::size_t>(m), 0);
  }
  finished_.reserve(static_cast<std::size_t>(config.steps_per_epoch));  // every rank's, merged
  if (comm.size() > 1) {
    global_obs_.setZero(config.num_envs, env_.obs_dim());
    send_.reserve(static_cast<std::size_t>(5 * config.steps_per_epoch));
    gathered_.reserve(static_cast<std::size_t>(5 * config.steps_per_epoch + comm.size()));
  }

  // The same initial parameters on every rank (they are drawn from the same stream;
  // rank 0's are broadcast so that nothing else can make them differ).
  comm.broadcast(agent_.policy.params().data(), agent_.policy.num_params(), 0);
  comm.broadcast(agent_.reward_critic.params().data(), agent_.reward_critic.num_params(), 0);
  comm.broadcast(agent_.cost_critic.params().data(), agent_.cost_critic.num_params(), 0);
  if (agent_.twin_cost) {
    comm.broadcast(agent_.cost_critic2.params().data(), agent_.cost_critic2.num_params(), 0);
    twin_r_.setZero(std::max(buffer_.size(), config.estimation_error_episodes));
    twin_c_.setZero(twin_r_.size());
  }
}

void Trainer::critic_values(ChunkedBatch& batch, const RowMat& obs, Index n, Vec& v_r, Vec& v_c) {
  batch.values(*pool_, agent_.reward_critic, agent_.cost_critic, obs, n, v_r, v_c);
  if (!agent_.twin_cost) return;
  batch.values(*pool_, agent_.reward_critic, agent_.cost_critic2, obs, n, twin_r_, twin_c_);
  v_c.head(n) = v_c.head(n).cwiseMax(twin_c_.head(n));
}

std::unique_ptr<MiceCost> Trainer::make_mice() const {
  return std::make_unique<MiceCost>(
      config_.mice, env_.num_envs(), buffer_.steps_per_env(), env_.obs_dim(), env_.act_dim(),
      std::max(1, env_.task().spec().max_episode_steps), derive_seed(config_.seed, kMiceStream),
      *comm_, first_env_, pool_.get(), config_.precision);
}

void Trainer::network_input(const RowMat& raw, Index e0, RowMat& out) {
  if (!saute_) {
    normalize_obs(normalizer_, config_.obs_normalize, raw, out);
    return;
  }
  RowMat& scratch = raw.rows() == 1 ? final_scratch_ : obs_scratch_;
  normalize_obs(normalizer_, config_.obs_normalize, raw, scratch);
  out.leftCols(raw.cols()) = scratch;
  out.col(raw.cols()) = saute_->z().segment(e0, raw.rows());
}

void Trainer::check_finite(const LogRow& row) const {
  // Every learned number and every loss of the update (the Metrics/* window means are
  // NaN by design while no episode has ended).
  auto first_bad = [](const Vec& v) -> Index {
    for (Index i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) return i;
    return -1;
  };
  const std::pair<const char*, const Vec*> parts[] = {
      {"policy parameter", &agent_.policy.params()},
      {"reward critic parameter", &agent_.reward_critic.params()},
      {"cost critic parameter", &agent_.cost_critic.params()},
      {"second cost critic parameter", &agent_.cost_critic2.params()}};
  for (const auto& [what, v] : parts)
    if (const Index i = first_bad(*v); i >= 0)
      throw NumericalError(
          fmt::format("training diverged in epoch {}: {} {} is {} after the update", epoch_ + 1,
                      what, i, (*v)[i]));
  for (const auto& [name, value] : row.columns())
    if (!std::isfinite(value) && name.rfind("Metrics/", 0) != 0 &&
        name.rfind("Estimate/", 0) != 0 && name != "MICE/Beta" && name != "MICE/GeneratorLoss")
      throw NumericalError(
          fmt::format("training diverged in epoch {}: {} is {}", epoch_ + 1, name, value));
}

void Trainer::check_ranks_agree() const {
  if (comm_->size() == 1) return;
  // A fingerprint of the learned parameters: rank 0's against every rank's.
  double mine[3] = {agent_.policy.params().sum(), agent_.reward_critic.params().sum(),
                    agent_.cost_critic.params().sum() + agent_.cost_critic2.params().sum()};
  double root[3] = {mine[0], mine[1], mine[2]};
  comm_->broadcast(root, 3, 0);
  double differs = (mine[0] != root[0] || mine[1] != root[1] || mine[2] != root[2]) ? 1.0 : 0.0;
  if (comm_->sum(differs) > 0)
    throw NumericalError("data-parallel ranks diverged at epoch " + std::to_string(epoch_ + 1) +
                         ": their parameters differ (the MPI reduction did not give every "
                         "rank the same bits)");
}

void Trainer::update_normalizer() {
  if (comm_->size() == 1) {
    normalizer_.update(env_.observations());
    return;
  }
  // All ranks' rows in global order: each writes its own rows, zeros elsewhere, summed.
  global_obs_.setZero();
  global_obs_.middleRows(first_env_, env_.num_envs()) = env_.observations();
  comm_->allreduce_sum(global_obs_.data(), global_obs_.size());
  normalizer_.update(global_obs_);
}

void Trainer::normalize_step(RunningNormalizer& norm, const Vec& values, Vec& out) {
  // OmniSafe's Normalizer.normalize: push the step's values, then standardize them with
  // the updated statistics (docs/parity.md 1.2).
  step_in_.col(0) = values;
  if (comm_->size() == 1) {
    norm.update(step_in_);
  } else {
    global_step_.setZero();
    global_step_.middleRows(first_env_, env_.num_envs()) = step_in_;
    comm_->allreduce_sum(global_step_.data(), global_step_.size());
    norm.update(global_step_);
  }
  norm.normalize(step_in_, step_out_);
  out = step_out_.col(0);
}

void Trainer::push_episodes() {
  if (comm_->size() == 1) {
    for (const Finished& f : finished_) window_.push(f.episode);
    return;
  }
  // Every rank's episodes as records [step, env, return, cost, length], in rank order.
  send_.clear();
  for (const Finished& f : finished_)
    send_.insert(send_.end(), {f.step, f.env, f.episode.ret, f.episode.cost, f.episode.len});
  comm_->gather_concat(send_, gathered_);
  const std::vector<double>& data = gathered_;
  const auto total = static_cast<Index>(data.size() / 5);

  // The order of a one-process run: by step, then by environment.
  finished_.clear();
  for (Index i = 0; i < total; ++i)
    finished_.push_back(
        {data[5 * i], data[5 * i + 1], Episode{data[5 * i + 2], data[5 * i + 3], data[5 * i + 4]}});
  std::sort(finished_.begin(), finished_.end(), [](const Finished& a, const Finished& b) {
    return a.step != b.step ? a.step < b.step : a.env < b.env;
  });
  for (const Finished& f : finished_) window_.push(f.episode);
}

// One epoch of experience (docs/parity.md 1.1): reset every env, step them together with one
// batched policy pass per step, end paths on termination (bootstrap 0), truncation
// (bootstrap V of the final observation) or at the end of the epoch (bootstrap V(s_T);
// the partial episode is not logged). The critics' values are computed afterwards for
// the whole epoch at once (finish_paths): the critics do not change during a rollout.
double Trainer::rollout() {
  const Index n = env_.num_envs(), steps = buffer_.steps_per_env();
  const bool norm = config_.obs_normalize;
  buffer_.clear();
  path_ends_.clear();
  finished_.clear();
  boot_rows_ = 0;
  env_.reset(derive_seed(derive_seed(config_.seed, kEnvStream), static_cast<std::uint64_t>(epoch_)),
             first_env_);
  if (saute_) saute_->reset();
  if (norm) update_normalizer();
  network_input(env_.observations(), 0, obs_);
  ep_ret_.setZero();
  ep_cost_.setZero();
  ep_len_.setZero();
  double epoch_cost = 0.0;

  for (Index t = 0; t < steps; ++t) {
    // Act: actions and their log-probabilities from one policy pass.
    agent_.policy.sample(obs_, sample_rngs_, pws_, act_, logp_);
    for (Index e = 0; e < n; ++e) {
      buffer_.obs().row(buffer_.row(e, t)) = obs_.row(e);
      buffer_.actions().row(buffer_.row(e, t)) = act_.row(e);
    }

    // A policy gone non-finite stops the run here (exit 1), not in the env's input check.
    if (!act_.allFinite())
      throw NumericalError(
          fmt::format("training diverged in epoch {}, step {}: the policy's "
                      "action is not finite",
                      epoch_ + 1, t));

    // Step every environment (autoreset); Saute's z takes the step's costs and replaces
    // the rewards once the budget is spent (then restarts at 1 where an episode ended);
    // then the new observations are normalized (with z appended).
    env_.step(act_);
    if (saute_) {
      for (Index e = 0; e < n; ++e) {
        const auto ue = static_cast<std::size_t>(e);
        done_[ue] = env_.terminated()[ue] != 0 || env_.truncated()[ue] != 0;
      }
      saute_->step(env_.rewards(), env_.costs(), done_, step_r_);
    }
    if (norm) update_normalizer();
    network_input(env_.observations(), 0, obs_);

    // The buffer's rewards and costs, standardized when their key is on (OmniSafe's
    // RewardNormalize and CostNormalize; never with Saute); the episode sums stay raw.
    if (config_.reward_normalize) normalize_step(reward_norm_, env_.rewards(), step_r_);
    if (config_.cost_normalize) normalize_step(cost_norm_, env_.costs(), step_c_);
    const Vec& step_r = config_.reward_normalize || saute_ ? step_r_ : env_.rewards();
    const Vec& step_c = config_.cost_normalize ? step_c_ : env_.costs();

    // Book-keeping per environment: rewards, costs, ends of paths and episodes.
    for (Index e = 0; e < n; ++e) {
      const double r = env_.rewards()[e], c = env_.costs()[e];
      buffer_.store(e, t, logp_[e], step_r[e], step_c[e], c);
      ep_ret_[e] += r;
      ep_cost_[e] += c;
      ep_len_[e] += 1;
      epoch_cost += c;
      const bool terminated = env_.terminated()[static_cast<std::size_t>(e)] != 0;
      const bool truncated = env_.truncated()[static_cast<std::size_t>(e)] != 0;
      const bool done = terminated || truncated;
      if (!done && t + 1 < steps) continue;
      PathEnd end{e, t, -1};
      if (!terminated) {
        // Bootstrap from the final observation (truncation) or the next one (epoch end).
        end.boot_row = boot_rows_++;
        if (truncated) {
          // With Saute the final observation carries the restarted z = 1, as OmniSafe's
          // SauteAdapter.step augments info['final_observation'] after the reset.
          final_raw_ = env_.final_observations().middleRows(e, 1);
          network_input(final_raw_, e, final_obs_);
          boot_obs_.row(end.boot_row) = final_obs_.row(0);
        } else {
          boot_obs_.row(end.boot_row) = obs_.row(e);
        }
      }
      path_ends_.push_back(end);
      if (done) {
        finished_.push_back({static_cast<double>(t), static_cast<double>(first_env_ + e),
                             Episode{ep_ret_[e], ep_cost_[e], ep_len_[e]}});
        ep_ret_[e] = ep_cost_[e] = ep_len_[e] = 0.0;
      }
    }
  }
  push_episodes();
  finish_paths();
  return comm_->sum(epoch_cost) / static_cast<double>(config_.steps_per_epoch);
}

void Trainer::finish_paths() {
  critic_values(values_, buffer_.obs(), buffer_.size(), buffer_.values_r(), buffer_.values_c());
  critic_values(values_, boot_obs_, boot_rows_, boot_r_, boot_c_);
  // MICE (algorithm 1): the memory takes the epoch's paths, then c^I of every step enters
  // the cost series of the GAE below.
  if (mice_) {
    spans_.clear();
    std::vector<Index>& next = mice_begin_;
    next.assign(static_cast<std::size_t>(buffer_.num_envs()), 0);
    for (const PathEnd& end : path_ends_) {
      const auto e = static_cast<std::size_t>(end.env);
      spans_.push_back({end.env, buffer_.row(end.env, next[e]), buffer_.row(end.env, end.t_end) + 1,
                        end.boot_row >= 0 ? boot_c_[end.boot_row] : 0.0});
      next[e] = end.t_end + 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    mice_offset_ = mice_->apply(buffer_, spans_, static_cast<int>(epoch_), config_.cost_limit,
                                config_.gae.gamma);
    mice_seconds_ = seconds_since(t0);
  }
  for (const PathEnd& end : path_ends_) {
    const bool boot = end.boot_row >= 0;
    buffer_.finish_path(end.env, end.t_end, boot ? boot_r_[end.boot_row] : 0.0,
                        boot ? boot_c_[end.boot_row] : 0.0, config_.gae);
  }
}

void Trainer::run_epoch(LogRow& row) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cost_per_step = rollout();
  const double t_rollout = seconds_since(t0);
  buffer_.normalize_advantages(config_.gae, *comm_);

  // J_C for the update: the window mean; while no episode has ended yet, the epoch's
  // cost per step times the episode limit (an unbiased guess for untruncated episodes).
  const Episode m = window_.mean();
  const int max_steps = env_.task().spec().max_episode_steps;
  UpdateContext ctx;
  // MICE: J_C + the constraint offset (I_hat_k, docs/deep.md), for CPO's c and PIDLag's y_k.
  ctx.ep_cost = (window_.empty() ? cost_per_step * max_steps : m.cost) + mice_offset_;
  ctx.ep_len = window_.empty() ? max_steps : m.len;
  ctx.cost_limit = config_.cost_limit;
  ctx.epoch = static_cast<int>(epoch_);
  ctx.total_epochs = static_cast<int>(config_.epochs());
  ctx.pool = pool_.get();
  ctx.comm = comm_;
  ctx.minibatch_per_rank = config_.minibatch_per_rank;
  ctx.gae = config_.gae;

  row.set("Train/Epoch", static_cast<double>(epoch_ + 1));
  row.set("TotalEnvSteps", static_cast<double>((epoch_ + 1) * config_.steps_per_epoch));
  row.set("Metrics/EpRet", m.ret);
  row.set("Metrics/EpCost", m.cost);
  row.set("Metrics/EpLen", m.len);
  row.set("Metrics/Episodes", static_cast<double>(window_.size()));
  row.set("Train/JcUsed", ctx.ep_cost);
  row.set("Rollout/CostPerStep", cost_per_step);
  // Means over every rank's rows (for one rank: Eigen's mean, sum / size).
  const double rows = static_cast<double>(config_.steps_per_epoch);
  const double v_r = comm_->sum(buffer_.values_r().sum()) / rows;
  row.set("Value/Adv_r_raw_mean", comm_->sum(buffer_.target_r().sum()) / rows - v_r);
  row.set("Value/V_r_mean", v_r);
  row.set("Value/V_c_mean", comm_->sum(buffer_.values_c().sum()) / rows);
  if (mice_) mice_->log(row);
  if (saute_) {
    // Simmer's budget step from this epoch's J_C, before the update (ppo_simmer_pid.py
    // _update); the next epoch's resets start z at the new B / B_upper.
    row.set("Saute/UnsafeShare", comm_->sum(saute_->unsafe_steps()) / comm_->sum(saute_->steps()));
    saute_->control(ctx.ep_cost);
    row.set("Saute/Budget", saute_->budget());
  }

  const auto t1 = std::chrono::steady_clock::now();
  algo_->update(buffer_, ctx, agent_, update_rng_, row);
  const double t_update = seconds_since(t1), t_total = seconds_since(t0);
  if (fault_epoch_ == epoch_ + 1)  // test hook: MICE_FAULT_NAN_EPOCH
    agent_.policy.params()[0] = std::numeric_limits<double>::quiet_NaN();
  check_finite(row);
  check_ranks_agree();
  const auto t2 = std::chrono::steady_clock::now();
  if (est_env_) estimate_cost_value(row);
  const double t_estimate = seconds_since(t2);
  ++epoch_;

  row.set("Time/Rollout", t_rollout);
  row.set("Time/Update", t_update);
  row.set("Time/Epoch", t_total);
  if (mice_) row.set("Time/Mice", mice_seconds_);      // part of Time/Rollout
  if (est_env_) row.set("Time/Estimate", t_estimate);  // not part of Time/Epoch
  row.set("Time/FPS", static_cast<double>(config_.steps_per_epoch) / t_total);
}

void Trainer::intrinsic_profile(LogRow& row) const {
  row.set("Train/Epoch", static_cast<double>(epoch_));
  if (!mice_) return;
  const Vec& bins = mice_->by_step();
  for (Index b = 0; b < bins.size(); ++b)
    row.set(fmt::format("Step/{}", b * MiceCost::kStepBin), bins[b]);
}

void Trainer::estimate_cost_value(LogRow& row) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double v_start = nan, mc = nan;
  if ((epoch_ + 1) % config_.estimation_error_every == 0) {
    // Fresh episodes from the start distribution, with their own seeds and action streams
    // for this epoch; the normalizer is read, never updated.
    const Index m = est_env_->num_envs();
    const std::uint64_t epoch = static_cast<std::uint64_t>(epoch_);
    est_env_->reset(derive_seed(derive_seed(config_.seed, kEstimateEnvStream), epoch), 0);
    for (Index e = 0; e < m; ++e)
      est_rngs_[static_cast<std::size_t>(e)].seed(
          derive_seed(derive_seed(derive_seed(config_.seed, kEstimateSampleStream), epoch),
                      static_cast<std::uint64_t>(e)));
    const bool norm = config_.obs_normalize;
    normalize_obs(normalizer_, norm, est_env_->observations(), est_obs_);
    critic_values(est_values_, est_obs_, m, est_v_r_, est_v_c_);

    // Each episode's discounted extrinsic cost until its first termination or truncation.
    std::vector<char>& done = est_done_;
    std::fill(done.begin(), done.end(), 0);
    Vec& discounted = est_cost_;
    discounted.setZero();
    double discount = 1.0;
    Index open = m;
    const Index limit = std::max(1, env_.task().spec().max_episode_steps);
    for (Index t = 0; t < limit && open > 0; ++t) {
      agent_.policy.sample(est_obs_, est_rngs_, est_pws_, est_act_, est_logp_);
      est_env_->step(est_act_);
      normalize_obs(normalizer_, norm, est_env_->observations(), est_obs_);
      for (Index e = 0; e < m; ++e) {
        const auto ue = static_cast<std::size_t>(e);
        if (done[ue]) continue;
        double c = est_env_->costs()[e];
        if (config_.cost_normalize) {
          // In the cost critic's units: standardized with the frozen cost statistics.
          step_in_(0, 0) = c;
          cost_norm_.normalize(step_in_.topRows(1), step_out_.topRows(1));
          c = step_out_(0, 0);
        }
        discounted[e] += discount * c;
        if (est_env_->terminated()[ue] || est_env_->truncated()[ue]) {
          done[ue] = 1;
          --open;
        }
      }
      discount *= config_.gae.gamma;
    }
    v_start = est_v_c_.mean();
    mc = discounted.mean();
  }
  row.set("Estimate/VcStart", v_start);
  row.set("Estimate/McCost", mc);
  row.set("Estimate/Error", v_start - mc);
}

double Trainer::raw_steps_per_second(Index steps) {
  const Index n = env_.num_envs(), iterations = std::max<Index>(1, (steps + n - 1) / n);
  std::vector<Rng> rngs = sample_rngs_;
  env_.reset(derive_seed(derive_seed(config_.seed, kEnvStream), ~std::uint64_t{0}), first_env_);
  network_input(env_.observations(), 0, obs_);
  const auto t0 = std::chrono::steady_clock::now();
  for (Index t = 0; t < iterations; ++t) {
    agent_.policy.sample(obs_, rngs, pws_, act_, logp_);
    env_.step(act_);
    network_input(env_.observations(), 0, obs_);
  }
  return static_cast<double>(iterations * n) / seconds_since(t0);
}

Json Trainer::checkpoint() const {
  // Random engines of every environment (global order) and of every rank's update.
  Json mine = Json::array();
  for (const Rng& r : sample_rngs_) mine.push_back(rng_to_string(r));
  const std::vector<std::string> all =
      comm_->allgather(Json{{"sample", mine}, {"update", rng_to_string(update_rng_)}}.dump());
  Json sample = Json::array(), update = Json::array();
  for (const std::string& text : all) {
    const Json r = Json::parse(text);
    for (const Json& e : r.at("sample")) sample.push_back(e);
    update.push_back(r.at("update"));
  }
  Json j{{"format", "mice-checkpoint"},
         {"version", kCheckpointVersion},
         {"algo", config_.algo},
         {"epoch", epoch_},
         {"total_env_steps", total_env_steps()},
         {"ranks", comm_->size()},
         {"params", params_to_json(config_)},
         {"agent", agent_.to_json()},
         {"algorithm", algo_->state()},
         {"normalizer", normalizer_.to_json()},
         {"window", window_.to_json()},
         {"rng", {{"sample", sample}, {"update", update}}}};
  if (mice_) j["mice"] = mice_->state();
  if (saute_) j["saute"] = saute_->to_json();
  if (config_.reward_normalize) j["reward_normalizer"] = reward_norm_.to_json();
  if (config_.cost_normalize) j["cost_normalizer"] = cost_norm_.to_json();
  return j;
}

void Trainer::restore(const Json& j, const std::string& where) {
  if (!j.is_object() || j.value("format", "") != "mice-checkpoint")
    throw InputError(where, "not a mice checkpoint (field 'format' is not \"mice-checkpoint\")");
  // The content against its checksum (a checkpoint of a build before checksums has none),
  // and no member this build does not write.
  verify_checksum(j, where);
  static const std::set<std::string> kFields = {
      "format",          "version", "algo",  "epoch",     "total_env_steps",
      "ranks",           "params",  "agent", "algorithm", "normalizer",
      "window",          "rng",     "mice",  "saute",     "reward_normalizer",
      "cost_normalizer", "checksum"};
  for (const auto& [key, value] : j.items())
    if (!kFields.count(key)) throw InputError(where + "." + key, "is not a field of a checkpoint");
  if (json_get<std::int64_t>(j, "version", where) != kCheckpointVersion)
    throw InputError(where + ".version", "unsupported checkpoint version (this build reads " +
                                             std::to_string(kCheckpointVersion) + ")");
  // A checkpoint of a build before the precision key was computed in double; any other
  // key added since it was written (minibatch_per_rank) had its default's behaviour.
  Json params = j.contains("params") ? j.at("params") : Json();
  if (params.is_object()) {
    if (!params.contains("precision")) params["precision"] = "double";
    const Json defaults = params_to_json(TrainConfig::for_algorithm(config_.algo));
    for (const auto& [key, value] : defaults.items())
      if (!params.contains(key)) params[key] = value;
  }
  if (json_get<std::string>(j, "algo", where) != config_.algo || !params.is_object() ||
      params != params_to_json(config_))
    throw InputError(where, "belongs to another configuration than the run's config.json");
  const std::int64_t ranks = json_get<std::int64_t>(j, "ranks", where);
  if (ranks != comm_->size())
    throw InputError(where + ".ranks", "was written by a run of " + std::to_string(ranks) +
                                           " rank(s); resume it with as many (mpirun -np " +
                                           std::to_string(ranks) + "), not " +
                                           std::to_string(comm_->size()));
  const std::int64_t epoch = json_get<std::int64_t>(j, "epoch", where);
  if (epoch < 0 || epoch > config_.epochs()) throw InputError(where + ".epoch", "out of range");
  if (j.contains("total_env_steps") &&
      json_get<std::int64_t>(j, "total_env_steps", where) != epoch * config_.steps_per_epoch)
    throw InputError(where + ".total_env_steps", "is not epoch x steps_per_epoch");
  if (!j.contains("agent") || !j.contains("algorithm") || !j.contains("normalizer") ||
      !j.contains("window") || !j.contains("rng"))
    throw InputError(where, "missing one of agent, algorithm, normalizer, window, rng");

  // Load everything into temporaries first, so a bad field leaves the trainer as it was.
  Agent agent = agent_;
  agent.load_json(j.at("agent"), where + ".agent");
  // The critics' optimizer and loss settings are the configuration's, not the file's.
  const nn::AdamParams adam{.lr = config_.critic_lr};
  const auto same_adam = [&](const nn::Adam& o) {
    const nn::AdamParams& p = o.params();
    return p.lr == adam.lr && p.beta1 == adam.beta1 && p.beta2 == adam.beta2 && p.eps == adam.eps;
  };
  for (const auto& [name, opt, critic] :
       {std::tuple{"reward", &agent.reward_opt, &agent.reward_critic},
        std::tuple{"cost", &agent.cost_opt, &agent.cost_critic}}) {
    if (!same_adam(*opt))
      throw InputError(where + ".agent." + name + "_opt",
                       "has other Adam settings than config.json (critic_lr " +
                           fmt::format("{}", config_.critic_lr) + ", PyTorch's betas and eps)");
    if (critic->weight_decay() != config_.critic_norm_coef)
      throw InputError(where + ".agent." + name + "_critic.weight_decay",
                       "differs from config.json's critic_norm_coef");
  }
  std::unique_ptr<Algorithm> algo = make_algorithm(config_);
  algo->load_state(j.at("algorithm"), where + ".algorithm");
  RunningNormalizer norm = RunningNormalizer::from_json(j.at("normalizer"), where + ".normalizer");
  if (norm.dim() != normalizer_.dim())
    throw InputError(where + ".normalizer", "has the wrong dimension");
  // Every epoch pushes each environment's reset and each step's observations (rollout).
  const Index pushed =
      config_.obs_normalize ? epoch * (config_.steps_per_epoch + config_.num_envs) : 0;
  if (norm.count() != pushed)
    throw InputError(where + ".normalizer.count",
                     fmt::format("is {}, but {} epochs of this configuration push {}", norm.count(),
                                 epoch, pushed));
  // The scalar normalizers of reward_normalize / cost_normalize.
  RunningNormalizer reward_norm = reward_norm_, cost_norm = cost_norm_;
  const auto scalar = [&](bool on, const char* field, RunningNormalizer& out) {
    if (!on) return;
    const std::string at = where + "." + field;
    if (!j.contains(field)) throw InputError(where, std::string("missing field ") + field);
    out = RunningNormalizer::from_json(j.at(field), at);
    if (out.dim() != 1) throw InputError(at, "must be a scalar normalizer (dimension 1)");
  };
  scalar(config_.reward_normalize, "reward_normalizer", reward_norm);
  scalar(config_.cost_normalize, "cost_normalizer", cost_norm);
  EpisodeWindow window(window_.capacity());
  window.from_json(j.at("window"), where + ".window");
  const Json& rng = j.at("rng");
  if (!rng.is_object() || !rng.contains("sample") || !rng.at("sample").is_array() ||
      rng.at("sample").size() != static_cast<std::size_t>(config_.num_envs) ||
      !rng.contains("update") || !rng.at("update").is_array() ||
      rng.at("update").size() != static_cast<std::size_t>(ranks))
    throw InputError(where + ".rng", "needs one sample engine per environment (" +
                                         std::to_string(config_.num_envs) +
                                         ") and one update engine per rank");
  std::unique_ptr<MiceCost> mice;
  if (mice_) {
    mice = make_mice();
    if (!j.contains("mice")) throw InputError(where, "missing field mice");
    mice->load_state(j.at("mice"), where + ".mice");
  }
  std::unique_ptr<SafetyState> saute;
  if (saute_) {
    saute = std::make_unique<SafetyState>(*saute_);
    if (!j.contains("saute")) throw InputError(where, "missing field saute");
    saute->load_json(j.at("saute"), where + ".saute");
  }
  std::vector<Rng> sample(sample_rngs_.size());
  for (std::size_t e = 0; e < sample.size(); ++e) {
    const Json& text = rng.at("sample")[static_cast<std::size_t>(first_env_) + e];
    const std::string at = where + ".rng.sample[" + std::to_string(first_env_ + e) + "]";
    if (!text.is_string()) throw InputError(at, "expected a random-engine state");
    sample[e] = rng_from_string(text.get<std::string>(), at);
  }
  const Json& utext = rng.at("update")[static_cast<std::size_t>(comm_->rank())];
  if (!utext.is_string()) throw InputError(where + ".rng.update", "expected a random-engine state");
  const Rng update = rng_from_string(utext.get<std::string>(), where + ".rng.update");

  agent_ = std::move(agent);
  algo_ = std::move(algo);
  if (mice) mice_ = std::move(mice);
  if (saute) saute_ = std::move(saute);
  normalizer_ = std::move(norm);
  reward_norm_ = std::move(reward_norm);
  cost_norm_ = std::move(cost_norm);
  window_ = std::move(window);
  sample_rngs_ = std::move(sample);
  update_rng_ = update;
  epoch_ = epoch;
}

}  // namespace mice::deep
