mice_add_test_suite(test_proofs unit
  SOURCES test_checks.cpp test_instances.cpp test_trust_region.cpp test_corpus.cpp
          test_search.cpp
  LIBS mice_proofs)

# End-to-end: `mice prove` exit statuses and bad input (exit 2).
add_test(NAME test_proofs:cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prove_cli.sh $<TARGET_FILE:mice>
         ${PROJECT_SOURCE_DIR}/proofs_check/corpus)
set_tests_properties(test_proofs:cli PROPERTIES LABELS integration)
