// Vector of environments of one task on a thread pool.
#include "deep/envs/vector_env.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"
#include "lib/rng.hpp"

namespace mice::deep {

namespace {

// Clamps the thread count to the number of environments, after checking both.
int pool_size(Index num_envs, int num_threads) {
  if (num_envs < 1) throw InputError("envs", "must be >= 1, got " + std::to_string(num_envs));
  if (num_threads < 1) {
    throw InputError("threads", "must be >= 1, got " + std::to_string(num_threads));
  }
  return static_cast<int>(std::min<Index>(num_envs, num_threads));
}

}  // namespace

VectorEnv::VectorEnv(std::shared_ptr<const TaskModel> task, Index num_envs, int num_threads)
    : VectorEnv(std::move(task), num_envs,
                std::make_shared<ThreadPool>(pool_size(num_envs, num_threads))) {}

VectorEnv::VectorEnv(std::shared_ptr<const TaskModel> task, Index num_envs,
                     std::shared_ptr<ThreadPool> pool)
    : task_(std::move(task)), pool_(std::move(pool)) {
  if (num_envs < 1) throw InputError("envs", "must be >= 1, got " + std::to_string(num_envs));
  if (!pool_) throw InputError("threads", "no thread pool");
  envs_.reserve(static_cast<std::size_t>(num_envs));
  for (Index i = 0; i < num_envs; ++i) envs_.push_back(make_env(task_));
  obs_ = RowMat::Zero(num_envs, obs_dim());
  final_obs_ = RowMat::Zero(num_envs, obs_dim());
  rewards_ = Vec::Zero(num_envs);
  costs_ = Vec::Zero(num_envs);
  terminated_.assign(static_cast<std::size_t>(num_envs), 0);
  truncated_.assign(static_cast<std::size_t>(num_envs), 0);
  infos_.assign(static_cast<std::size_t>(num_envs), StepInfo{});
}

VectorEnv::VectorEnv(const std::string& id, Index num_envs, int num_threads)
    : VectorEnv(load_task(id), num_envs, num_threads) {}

void VectorEnv::reset(std::uint64_t seed, Index first) {
  auto body = [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      envs_[i]->reset(derive_seed(seed, static_cast<std::uint64_t>(first + i)),
                      std::span<double>(obs_.row(i).data(), obs_.cols()));
    }
  };
  pool_->parallel_for(num_envs(), body);
}

void VectorEnv::step(const RowMat& actions) {
  // validate the whole batch before any environment moves
  if (actions.rows() != num_envs() || actions.cols() != act_dim()) {
    throw InputError("actions", "shape " + std::to_string(actions.rows()) + " x " +
                                    std::to_string(actions.cols()) + ", expected " +
                                    std::to_string(num_envs()) + " x " + std::to_string(act_dim()));
  }
  if (!actions.allFinite()) {
    for (Index i = 0; i < actions.rows(); ++i) {
      for (Index j = 0; j < actions.cols(); ++j) {
        if (!std::isfinite(actions(i, j))) {
          throw InputError("actions", "entry (" + std::to_string(i) + ", " + std::to_string(j) +
                                          ") is not finite");
        }
      }
    }
  }

  // step each environment; reset the ones whose episode ended
  auto body = [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      const std::span<double> row(obs_.row(i).data(), obs_.cols());
      const StepResult r =
          envs_[i]->step(std::span<const double>(actions.row(i).data(), actions.cols()), row);
      rewards_[i] = r.reward;
      costs_[i] = r.cost;
      terminated_[i] = r.terminated;
      truncated_[i] = r.truncated;
      infos_[i] = r.info;
      if (r.terminated || r.truncated) {
        final_obs_.row(i) = obs_.row(i);
        envs_[i]->reset(row);
      }
    }
  };
  pool_->parallel_for(num_envs(), body);
}

}  // namespace mice::deep
