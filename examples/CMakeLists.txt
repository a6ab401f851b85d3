# Examples a user copies into their own project; each is built and run by ctest so that
# it keeps working.
add_subdirectory(bound_test)
