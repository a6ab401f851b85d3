# mice_deep_algos: the rollout buffer with GAE, the on-policy algorithms (CPO, PID-Lagrangian PPO),
# their registry, and MICE's intrinsic cost in the deep module.
add_library(mice_deep_algos buffer.cpp common.cpp cpo.cpp episode_window.cpp mice.cpp pidlag.cpp
  registry.cpp)
target_link_libraries(mice_deep_algos PUBLIC mice_deep_nets mice_lagrange mice_cost)
