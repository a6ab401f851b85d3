# Networks: finite-difference gradient checks, Fisher-vector products, Adam,
# normalizer, serialization, no-allocation checks.
mice_add_test_suite(test_nn unit
  SOURCES alloc_count.cpp test_adam.cpp test_chunked_batch.cpp test_critic_normalizer.cpp test_mlp.cpp
          test_policy.cpp
  LIBS mice_deep_nets)
