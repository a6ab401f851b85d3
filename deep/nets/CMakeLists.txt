#mice_deep_nets : the Gaussian policy, value critics and the running normalizer.
add_library(mice_deep_nets chunked_batch.cpp critic.cpp gaussian_policy.cpp normalizer.cpp)
    target_link_libraries(mice_deep_nets PUBLIC mice_nn)
