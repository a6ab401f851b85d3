# End-to-end tests of the `mice` executable: exit statuses, messages, outputs.
foreach(case demo generate_solve_optimum bad_inputs usage nav)
  add_test(NAME cli:${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:mice>)
  set_tests_properties(cli:${case} PROPERTIES LABELS integration)
endforeach()
