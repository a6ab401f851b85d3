mice_add_test_suite(test_cmdp unit
  SOURCES test_evaluate.cpp test_optimal.cpp test_constrained.cpp test_io.cpp test_generators.cpp
  LIBS mice_cmdp)
