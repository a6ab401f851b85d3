# proofs_check: the paper's statements checked against exact finite-CMDP solutions.
add_library(mice_proofs
  bound.cpp
  checks.cpp
  exact.cpp
  instance.cpp
  plots.cpp
  search.cpp
  suite.cpp
)
target_link_libraries(mice_proofs PUBLIC mice_cmdp PRIVATE mice_cmdp_learning mice_plot NLopt::nlopt)
