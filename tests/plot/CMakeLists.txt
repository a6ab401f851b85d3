# PNG output of mice_plot (runs gnuplot; skips when it is not installed), and the
# `mice cmdp plot-grid` command end to end.
mice_add_test_suite(test_plot integration SOURCES test_plot.cpp LIBS mice_plot)
add_test(NAME test_plot:cli_plot_grid
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_grid_test.sh $<TARGET_FILE:mice>)
set_tests_properties(test_plot:cli_plot_grid PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
