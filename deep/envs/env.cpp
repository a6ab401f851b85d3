// The environment factory: the family of the task picks the class.
#include "deep/envs/env.hpp"

#include "deep/envs/nav_env.hpp"
#include "deep/envs/velocity_env.hpp"

namespace mice::deep {

std::unique_ptr<Env> make_env(std::shared_ptr<const TaskModel> task) {
  if (task->spec().family == TaskFamily::kNavigation) return std::make_unique<NavEnv>(task);
  return std::make_unique<VelocityEnv>(std::move(task));
}

}  // namespace mice::deep
