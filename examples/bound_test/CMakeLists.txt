# A user's regression test of the worst-case violation bound (docs/theory.md "Checking
# your own update"). In your own project: link mice_proofs and Catch2 the same way.
add_executable(example_bound_test test_my_update.cpp)
target_link_libraries(example_bound_test PRIVATE mice_proofs Catch2::Catch2)
add_test(NAME examples:bound_test COMMAND example_bound_test)
set_tests_properties(examples:bound_test PROPERTIES LABELS unit)
