# deep/algos: the GAE buffer, CPO's dual against brute force, PPO/PIDLag, MICE in the
# deep update, the shared data-parallel passes.
mice_add_test_suite(test_deep_algos unit
  SOURCES test_buffer.cpp test_cpo_dual.cpp test_ppo.cpp test_mice.cpp test_common.cpp
          test_updates.cpp test_saute.cpp
  LIBS mice_deep_train)
