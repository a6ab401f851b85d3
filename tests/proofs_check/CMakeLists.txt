# proofs_check/: the checks, instances, problem 9, the corpus, search and `mice bound`;
# `mice prove` and `mice bound` end to end.
mice_add_test_suite(test_proofs unit
  SOURCES test_checks.cpp test_instances.cpp test_trust_region.cpp test_corpus.cpp
          test_search.cpp test_bound.cpp test_certify.cpp
  LIBS mice_proofs)

# End-to-end: `mice prove` exit statuses and bad input (exit 2).
add_test(NAME test_proofs:cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prove_cli.sh $<TARGET_FILE:mice>
         ${PROJECT_SOURCE_DIR}/proofs_check/corpus)
set_tests_properties(test_proofs:cli PROPERTIES LABELS integration)

# End-to-end: `mice bound` on the gridworld and a garnet, and its bad input (exit 2).
add_test(NAME test_proofs:bound_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bound_cli.sh $<TARGET_FILE:mice>)
set_tests_properties(test_proofs:bound_cli PROPERTIES LABELS integration)
