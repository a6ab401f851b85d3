# A user's regression test of the worst-case violation bound (docs/theory.md "Checking
# your own update"): a sampled CPO step and a hand-written mixing update against the
# tightest applicable form. In your own project: link the same libraries, add_test it.
add_executable(example_bound_test test_my_update.cpp)
target_link_libraries(example_bound_test PRIVATE mice_proofs mice_cmdp_learning Catch2::Catch2)
add_test(NAME examples:bound_test COMMAND example_bound_test)
set_tests_properties(examples:bound_test PROPERTIES LABELS unit)
