# deep/nets: the Gaussian policy (KL, Fisher-vector products), critics and the observation
# normalizer, the chunked batches; no allocation after set-up.
mice_add_test_suite(test_deep_nets unit
  SOURCES ../../lib/nn/alloc_count.cpp test_chunked_batch.cpp test_critic_normalizer.cpp
          test_policy.cpp
  LIBS mice_deep_nets)
