mice_add_test_suite(test_tabular unit
  SOURCES test_cost_model.cpp test_qlearning.cpp test_experiments.cpp test_safe_training.cpp
          test_pictures.cpp
  LIBS mice_tabular mice_cost mice_nn mice_plot)
add_test(NAME test_tabular:cli_train
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_cli_test.sh $<TARGET_FILE:mice>)
set_tests_properties(test_tabular:cli_train PROPERTIES LABELS integration)
