# finite_cmdp/learning: extrinsic-intrinsic Q-learning (eq. 6), the experiments of lemma
# 2, theorem 3 and section 4.1, the tabular safe policy optimizers and their pictures;
# `mice cmdp train` end to end.
mice_add_test_suite(test_cmdp_learning unit
  SOURCES test_qlearning.cpp test_experiments.cpp test_safe_training.cpp test_pictures.cpp
          test_param_tables.cpp
  LIBS mice_cmdp_learning mice_cost mice_nn mice_plot)
add_test(NAME test_cmdp_learning:cli_train
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_cli_test.sh $<TARGET_FILE:mice>)
set_tests_properties(test_cmdp_learning:cli_train PROPERTIES LABELS integration)
