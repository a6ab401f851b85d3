# lib/: JSON and files (and their background writer), tables, parsing, parameters,
# threads, random numbers, the communicator; lib/lagrange and lib/stats; then lib's
# sub-libraries in their folders.
mice_add_test_suite(test_lib unit
  SOURCES test_json_io.cpp test_table.cpp test_parse.cpp test_params.cpp test_thread_pool.cpp
          test_file_writer.cpp test_rng.cpp test_comm.cpp lagrange/test_pid_lagrange.cpp lagrange/test_lagrange.cpp
          stats/test_stats.cpp
  LIBS mice_lib mice_lagrange mice_stats)

add_subdirectory(nn)
add_subdirectory(cost_model)
add_subdirectory(plot)
