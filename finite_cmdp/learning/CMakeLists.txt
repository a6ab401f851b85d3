# mice_tabular: extrinsic-intrinsic Q-learning (eq. 6) and the experiments of lemma 2,
# theorem 3 and section 4.1.
add_library(mice_tabular
  experiments.cpp
  qlearning.cpp
  sampler.cpp
)
target_link_libraries(mice_tabular PUBLIC mice_cmdp mice_cost)
