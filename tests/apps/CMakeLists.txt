# apps/: the `mice` executable end to end: exit statuses, messages, outputs, and the
# pictures of `mice cmdp plot-grid`.
foreach(case demo generate_solve_optimum bad_inputs usage nav)
  add_test(NAME test_apps:${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:mice>)
  set_tests_properties(test_apps:${case} PROPERTIES LABELS integration)
endforeach()
add_test(NAME test_apps:cli_plot_grid
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_grid_test.sh $<TARGET_FILE:mice>)
set_tests_properties(test_apps:cli_plot_grid PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
