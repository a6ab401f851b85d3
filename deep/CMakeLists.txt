# deep: MuJoCo tasks, policies and critics on Eigen, the on-policy algorithms.
# Each part is its own library; mice_deep bundles them.
add_subdirectory(nets)
add_subdirectory(envs)
add_subdirectory(algos)
add_subdirectory(train)
add_library(mice_deep INTERFACE)
target_link_libraries(mice_deep INTERFACE mice_deep_nets mice_deep_envs mice_deep_algos mice_deep_train)
