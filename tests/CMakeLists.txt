# Tests: one Catch2 executable per module (folders mirror the modules), registered
# test case by test case, plus CLI integration tests. Labels: unit (the Catch2 cases) and
# integration (command-line scripts and smoke runs); `make test` runs both.
include(Catch)
add_library(mice_catch_main OBJECT catch_main.cpp)
target_link_libraries(mice_catch_main PUBLIC Catch2::Catch2)

# mice_add_test_suite(NAME LABEL SOURCES... LIBS ...): one test executable.
function(mice_add_test_suite name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:mice_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE MICE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # -w NoTests: a ctest entry whose name filter matches no test case fails instead of
  # passing with nothing run (a ';' or an unbalanced '[' in a test name splits or breaks
  # the discovered name).
  catch_discover_tests(${name} TEST_PREFIX "${name}:" EXTRA_ARGS -w NoTests
                       PROPERTIES LABELS "${label}")
endfunction()

# One folder per source folder (tests/lib/nn tests lib/nn, ...), added in dependency order.
foreach(dir lib finite_cmdp proofs_check deep apps)
  add_subdirectory(${dir})
endforeach()
