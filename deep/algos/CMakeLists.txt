# mice_algos: the rollout buffer with GAE and the on-policy algorithms (CPO, PID-Lagrangian PPO).
add_library(mice_algos buffer.cpp common.cpp cpo.cpp episode_window.cpp pidlag.cpp)
target_link_libraries(mice_algos PUBLIC mice_deep_nets mice_lagrange)
