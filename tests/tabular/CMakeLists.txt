mice_add_test_suite(test_tabular unit
  SOURCES test_cost_model.cpp test_qlearning.cpp test_experiments.cpp
  LIBS mice_tabular mice_cost mice_nn)
