# mice_deep_algos: the rollout buffer with GAE, the parts of the on-policy algorithms (the
# policy steps of CPO and PPO, the Lagrange multipliers), their registry, and MICE's
# intrinsic cost in the deep module.
add_library(mice_deep_algos buffer.cpp common.cpp cpo.cpp episode_window.cpp mice.cpp natural_gradient.cpp
  multiplier.cpp ppo.cpp registry.cpp saute.cpp trpo.cpp cup.cpp)
target_link_libraries(mice_deep_algos PUBLIC mice_deep_nets mice_lagrange mice_cost)
