// The environment factory: the family of the task picks the class.
#include "deep/envs/env.hpp"

#include "deep/envs/nav_env.hpp"
#include "deep/envs/velocity_env.hpp"

namespace mice::deep {

Vec Env::reset(std::uint64_t seed) {
  Vec obs(obs_dim());
  reset(seed, std::span<double>(obs.data(), obs.size()));
  return obs;
}

std::unique_ptr<Env> make_env(std::shared_ptr<const TaskModel> task) {
  if (task->spec().family == TaskFamily::kNavigation) return std::make_unique<NavEnv>(task);
  return std::make_unique<VelocityEnv>(std::move(task));
}

}  // namespace mice::deep
