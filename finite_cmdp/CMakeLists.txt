# finite_cmdp: the model, exact solves, generators, the exact problem-9 trust-region solver.
add_library(mice_cmdp
  constrained.cpp
  evaluate.cpp
  generators.cpp
  io.cpp
  model.cpp
  optimal.cpp
  solver.cpp
  trust_region.cpp
)
target_link_libraries(mice_cmdp PUBLIC mice_lib PRIVATE mice_umfpack NLopt::nlopt)

# Tabular learners (eq. 6 Q-learning, tabular CPO/PIDLag) live in learning/.
add_subdirectory(learning)
