# deep/envs: unit tests of the tasks and environments, and the fidelity comparison with
# the reference model files (integration).
mice_add_test_suite(test_deep_envs unit
  SOURCES test_tasks.cpp test_velocity_env.cpp test_vector_env.cpp test_nav.cpp
  LIBS mice_deep_envs)
mice_add_test_suite(test_deep_envs_fidelity integration
  SOURCES test_fidelity.cpp test_fidelity_nav.cpp
  LIBS mice_deep_envs)
