# mice_cmdp_learning: extrinsic-intrinsic Q-learning (eq. 6), the experiments of lemma 2,
# theorem 3 and section 4.1, the tabular safe policy optimizers (CPO, PIDLag, MICE) and
# their pictures.
add_library(mice_cmdp_learning
  cpo.cpp
  episode_intrinsic.cpp
  episodes.cpp
  experiments.cpp
  pidlag.cpp
  pictures.cpp
  qlearning.cpp
  safe_training.cpp
  sampler.cpp
)
target_link_libraries(mice_cmdp_learning PUBLIC mice_cmdp mice_cost mice_plot mice_lagrange mice_stats)
