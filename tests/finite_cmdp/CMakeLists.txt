# finite_cmdp/: the model, exact evaluation, optima, the constrained optimum, files,
# generators; the tabular learners in learning/.
mice_add_test_suite(test_cmdp unit
  SOURCES test_evaluate.cpp test_optimal.cpp test_constrained.cpp test_io.cpp test_generators.cpp
  LIBS mice_cmdp)

add_subdirectory(learning)
